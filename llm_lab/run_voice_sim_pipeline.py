"""Spoken commands -> speech-to-text -> real LLM -> sanitize_commands() -> ROS 2 simulator.

    python3 run_voice_sim_pipeline.py --audio turn_left_and_sit.wav    # a recorded .wav (any rate)
    python3 run_voice_sim_pipeline.py --record 4                       # 4 s from the microphone
    python3 run_voice_sim_pipeline.py --record 4 --repeat              # again and again; Ctrl+C ends
    python3 run_voice_sim_pipeline.py --audio x.wav --mode mock        # no ROS 2 needed

Speech is only text: it always goes through the LLM and the safety filter. If the speech was not
understood the robot gets STOP, never a guess. Start `python -m pupper_bt.sim` first for --mode sim.
"""

import argparse
import sys

from _lab import failed, run_safely, show
from _pupper_path import PROMPT_PATH
from karel_pupper import KarelPupper
from pupper_bt import Pipeline, Transcriber, make_parser, record_audio


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    source = p.add_mutually_exclusive_group()
    source.add_argument("--audio", nargs="+", metavar="FILE.wav", help="recorded command(s)")
    source.add_argument("--record", type=float, metavar="SECONDS", default=None,
                        help="record from the microphone (3-5 s; the default when no --audio)")
    p.add_argument("--repeat", action="store_true", help="keep recording until Ctrl+C")
    p.add_argument("--parser", default="ollama", choices=["ollama", "openai", "rules", "mock"])
    p.add_argument("--whisper-model", default=None, help="faster-whisper model path or name")
    p.add_argument("--mode", default="sim", choices=["sim", "mock"])
    p.add_argument("--namespace", default="")
    p.add_argument("-v", "--verbose", action="store_true", help="also show the model's raw text (JSON)")
    args = p.parse_args(argv)

    robot = KarelPupper(mode=args.mode, namespace=args.namespace)

    def body():
        pipeline = Pipeline(parser=make_parser(args.parser, config=robot.config, prompt_path=PROMPT_PATH),
                            robot=robot, transcriber=Transcriber(model=args.whisper_model, config=robot.config))
        any_failed = False
        while True:
            for path in args.audio or [record_audio(args.record or 4.0)]:
                print(f"Audio: {path}")
                turn = pipeline.plan_audio(path)
                show(turn, "LLM", args.verbose)
                turn = pipeline.execute(turn)
                any_failed |= failed(turn)
                print()
            if args.audio or not args.repeat:
                return 1 if any_failed else 0

    return run_safely(robot, body)

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
