"""Step 2 of the lab: the whole command flow with the simple mock parser and the mock robot.

    python3 run_mock_pipeline.py                                 # type commands; quit or Ctrl+D ends
    python3 run_mock_pipeline.py "Please move forward and then turn left." "Run into the wall."
    python3 run_mock_pipeline.py --verbose "Say hello."           # also the parser's raw text
    echo "Can you say hello?" | python3 run_mock_pipeline.py

user text -> mock parser -> raw command text -> sanitize_commands() -> KarelPupper (mock)
"""

import argparse
import sys

from _lab import run_loop
from karel_pupper import KarelPupper
from pupper_bt import MockParser, Pipeline, accept_flags


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("commands", nargs="*", help="commands to run (default: read them interactively)")
    p.add_argument("-v", "--verbose", action="store_true", help="also show the parser's raw text")
    args = p.parse_args(argv)
    accept_flags(p)  # pupper_bt's hints name only these flags
    robot = KarelPupper(mode="mock")
    pipeline = Pipeline(parser=MockParser(config=robot.config), robot=robot)
    return run_loop(pipeline, args.commands, verbose=args.verbose)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
