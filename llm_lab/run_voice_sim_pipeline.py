"""Spoken commands -> speech-to-text -> real LLM -> sanitize_commands() -> ROS 2 simulator.

    python3 run_voice_sim_pipeline.py --audio turn_left_and_sit.wav    # a recorded .wav (any rate)
    python3 run_voice_sim_pipeline.py --record 4                       # 4 s from the microphone
    python3 run_voice_sim_pipeline.py --record 4 --repeat              # again and again; Ctrl+C ends
    python3 run_voice_sim_pipeline.py --audio x.wav --mode mock        # no ROS 2 needed
    python3 run_voice_sim_pipeline.py --listen                         # listen continuously; say "stop" to interrupt
    python3 run_voice_sim_pipeline.py --listen --audio-stream s.wav    # a recording, streamed in real time

Speech is only text: it always goes through the LLM and the safety filter. If the speech was not
understood the robot gets STOP, never a guess. Start `python -m pupper_bt.sim` first for --mode sim.
"""

import argparse
import sys

from _lab import decide, failed, run_safely, supervised
from _pupper_path import PROMPT_PATH
from karel_pupper import KarelPupper
from pupper_bt import (MonotonicClock, Pipeline, TerminalConfirm, Transcriber, accept_flags, make_parser,
                       record_audio)


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    source = p.add_mutually_exclusive_group()
    source.add_argument("--audio", nargs="+", metavar="FILE.wav", help="recorded command(s)")
    source.add_argument("--record", type=float, metavar="SECONDS", default=None,
                        help="record from the microphone (3-5 s; the default when no --audio)")
    source.add_argument("--listen", action="store_true",
                        help='listen continuously, act when speech ends; "stop" interrupts a running plan')
    p.add_argument("--audio-stream", metavar="FILE.wav", help="with --listen: stream a recording instead of the microphone")
    p.add_argument("--wake-word", metavar="WORD", help="with --listen: act only on speech starting with WORD")
    p.add_argument("--repeat", action="store_true", help="keep recording until Ctrl+C")
    p.add_argument("--parser", default="ollama", choices=["ollama", "openai", "rules", "mock"])
    p.add_argument("--whisper-model", default=None, help="faster-whisper model path or name")
    p.add_argument("--mode", default="sim", choices=["sim", "mock", "real"],
                   help="mock: no ROS 2 needed; real: a Pupper v3, each plan confirmed by you")
    p.add_argument("--namespace", default="")
    p.add_argument("-v", "--verbose", action="store_true", help="also show the model's raw text (JSON)")
    args = p.parse_args(argv)
    accept_flags(p)  # pupper_bt's hints name only these flags

    if (args.audio_stream or args.wake_word) and not args.listen:
        p.error("--audio-stream and --wake-word work only with --listen")
    if args.mode == "real" and args.listen:
        p.error("--listen is not available with --mode real: a person confirms every plan; use --record 4")
    # Listening is real time, so even the mock robot runs on the wall clock then.
    robot = KarelPupper(mode=args.mode, namespace=args.namespace,
                        **({"clock": MonotonicClock()} if args.listen else {}))

    def body():
        # At a terminal, what the grammar could not verify is asked about once ([y/N]); listening,
        # nobody can be asked, so the listener refuses it.
        ask = TerminalConfirm() if TerminalConfirm.available() and not args.listen else None
        pipeline = Pipeline(parser=make_parser(args.parser, config=robot.config, prompt_path=PROMPT_PATH),
                            robot=robot, transcriber=Transcriber(model=args.whisper_model, config=robot.config),
                            confirm=ask)
        supervisor = supervised(pipeline)
        if args.listen:
            return listen(pipeline)
        any_failed = False
        while True:
            for path in args.audio or [record_audio(args.record or 4.0)]:
                print(f"Audio: {path}")
                turn = decide(pipeline, pipeline.plan_audio(path), args.verbose, supervisor)
                turn = pipeline.execute(turn)
                any_failed |= failed(turn)
                print()
            if args.audio or not args.repeat:
                return 1 if any_failed else 0

    def listen(pipeline):
        from pupper_bt import ListenOptions, Listener, MicrophoneSource, WavStreamSource

        if args.audio_stream:
            source = WavStreamSource(args.audio_stream, clock=robot.clock, lead_s=0.3).load()
        else:
            source = MicrophoneSource(clock=robot.clock)
        print("Loading the speech model ... then speak; say \"stop\" to interrupt, Ctrl+C to end.")
        listener = Listener(source=source, pipeline=pipeline, options=ListenOptions(wake_word=args.wake_word),
                            on_status=lambda line: print(f"[listen] {line}", file=sys.stderr, flush=True))
        records = listener.run()
        return 1 if any(r.get("status") == "FAILURE" or r.get("error") for r in records) else 0

    return run_safely(robot, body)

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
