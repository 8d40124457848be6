"""Text commands -> real LLM -> sanitize_commands() -> KarelPupper(mode="sim") -> ROS 2 simulator.

Start the simulator first, in another terminal: `python -m pupper_bt.sim` (or the launch file).

    python3 run_sim_llm_pipeline.py                                   # type commands; quit ends
    python3 run_sim_llm_pipeline.py "Stand up." "Move forward." "Run into the wall."
    python3 run_sim_llm_pipeline.py --parser rules "Turn left."       # no LLM at hand

The LLM is reached at $OLLAMA_URL with $OLLAMA_MODEL and llm_prompt.txt. It never publishes to ROS 2:
only validated commands reach the bridge.
"""

import argparse
import sys

from _lab import run_loop
from _pupper_path import PROMPT_PATH
from karel_pupper import KarelPupper
from pupper_bt import Pipeline, PupperError, accept_flags, make_parser


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("commands", nargs="*", help="commands to run (default: read them interactively)")
    p.add_argument("--parser", default="ollama", choices=["ollama", "openai", "rules", "mock"])
    p.add_argument("--namespace", default="", help="ROS 2 namespace of the simulator or robot")
    p.add_argument("--mode", default="sim", choices=["sim", "mock", "real"],
                   help="mock: no ROS 2 needed; real: a Pupper v3, each plan confirmed by you")
    p.add_argument("-v", "--verbose", action="store_true", help="also show the model's raw text (JSON)")
    args = p.parse_args(argv)
    accept_flags(p)  # pupper_bt's hints name only these flags
    robot = KarelPupper(mode=args.mode, namespace=args.namespace)
    try:
        parser = make_parser(args.parser, config=robot.config, prompt_path=PROMPT_PATH)
    except PupperError as exc:  # e.g. an unreadable llm_prompt.txt
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return run_loop(Pipeline(parser=parser, robot=robot), args.commands, verbose=args.verbose)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
