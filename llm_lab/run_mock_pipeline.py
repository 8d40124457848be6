"""Step 2 of the lab: the whole command flow with the simple mock parser and the mock robot.

    python3 run_mock_pipeline.py                                 # type commands; quit or Ctrl+D ends
    python3 run_mock_pipeline.py "Please move forward and then turn left." "Run into the wall."
    echo "Can you say hello?" | python3 run_mock_pipeline.py

user text -> mock parser -> raw command text -> sanitize_commands() -> KarelPupper (mock)
"""

import sys

from _lab import run_loop
from karel_pupper import KarelPupper
from pupper_bt import MockParser, Pipeline


def main(argv):
    pipeline = Pipeline(parser=MockParser(), robot=KarelPupper(mode="mock"))
    return run_loop(pipeline, argv, "Mock parser")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
