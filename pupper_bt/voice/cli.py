"""``python -m pupper_bt.run --listen``: the command line's listening mode.

run.py only wires the flags to :func:`listen`; this module builds the source, the pipeline and the
listener, and runs until the stream ends or Ctrl+C (the robot is stopped and closed either way).
Printing stays in run.py: status lines and records go out through the callables it passes.
"""

from __future__ import annotations

import argparse
import logging
import threading
from typing import Any, Callable

from ..backends import make_backend
from ..clock import MonotonicClock
from ..commands import load_config
from ..errors import InputError
from ..karel import KarelPupper
from ..pipeline import Pipeline

__all__ = ["listen", "add_arguments"]

log = logging.getLogger("pupper_bt")


def add_arguments(parser: argparse.ArgumentParser, group: Any) -> None:
    """The listening flags (``--listen`` itself goes in run.py's input group)."""
    group.add_argument("--audio-stream", metavar="FILE.wav", type=argparse.FileType("rb"),
                       help="with --listen: stream this recording in real time instead of the microphone")
    group.add_argument("--push-to-talk", action="store_true",
                       help="with --listen: press Enter to start and again to end each command")
    group.add_argument("--wake-word", metavar="WORD",
                       help='with --listen: act only on speech that starts with WORD (e.g. pupper); stop words interrupt a running plan without it')
    group.add_argument("--max-command-age", metavar="S", type=float, default=None,
                       help="with --listen: drop a spoken command whose plan is not ready S seconds after "
                            "it was said (default 5; a slow model's late answer never moves the robot)")
    if "--allow-unverified" not in parser._option_string_actions:
        group.add_argument("--allow-unverified", action="store_true",
                           help="run model plans that could not be verified (listen mode refuses them)")


def _check(args: argparse.Namespace) -> None:
    if not args.listen:
        used = [flag for flag, value in (("--audio-stream", args.audio_stream), ("--push-to-talk", args.push_to_talk),
                                         ("--wake-word", args.wake_word),
                                         ("--max-command-age", args.max_command_age is not None)) if value]
        if used:
            raise InputError(f"{used[0]} works only with --listen: add --listen")
    if args.wake_word is not None and not any(ch.isalpha() for ch in args.wake_word):
        raise InputError(f"--wake-word needs a word, not {args.wake_word!r}: e.g. --wake-word pupper")
    age = args.max_command_age
    if age is not None and not (0.5 <= age <= 120):  # NaN fails this too
        raise InputError(f"--max-command-age must be 0.5 to 120 seconds, not {age:g}: e.g. --max-command-age 4")
    if args.dry_run:
        raise InputError("--dry-run does not combine with --listen: try a command with --text --dry-run")


def listen(
    args: argparse.Namespace,
    *,
    status: Callable[[str], None],
    on_record: Callable[[dict], None] | None,
    echo: Callable[[str], None] | None,
    choose_parser: Callable[[Any], Any],
    read_line: Callable[[], str] | None = None,
) -> list[dict]:
    """Listen until the stream ends; the records. Raises PupperError (one line) or KeyboardInterrupt."""
    _check(args)
    from ..speech import Transcriber
    from .listener import Listener
    from .options import ListenOptions
    from .source import MicrophoneSource, WavStreamSource

    config = load_config(args.config)
    clock = MonotonicClock()  # listening happens in real time, whatever the backend
    options: dict[str, Any] = {}
    if args.backend in ("mock", "sim"):
        options["echo"] = echo
    if args.backend == "ros2":
        options["namespace"] = args.namespace
    backend = make_backend(args.backend, clock=clock, config=config, **options)
    robot = KarelPupper(backend=backend, clock=clock, config=config)
    try:
        allow = bool(getattr(args, "allow_unverified", False))
        age = {} if args.max_command_age is None else {"max_command_age_s": args.max_command_age}
        prefix = f"{args.wake_word.strip().capitalize()}," if args.wake_word else ""
        transcriber = Transcriber(model=args.whisper_model, config=config, prompt_prefix=prefix)
        pipeline = Pipeline(parser=choose_parser(config), robot=robot, transcriber=transcriber,
                            history=False if args.no_history else args.history,
                            allow_unverified=allow)
        if args.audio_stream is not None:
            path = args.audio_stream.name
            args.audio_stream.close()
            source: Any = WavStreamSource(path, clock=clock, lead_s=0.3).load()
        else:
            source = MicrophoneSource(clock=clock)
        listener = Listener(source=source, pipeline=pipeline, on_status=status, on_record=on_record,
                            options=ListenOptions(wake_word=args.wake_word, push_to_talk=args.push_to_talk,
                                                  allow_unverified=allow, **age))
        status("loading the speech model ...")
        if args.push_to_talk:
            _start_enter_reader(listener, read_line or input)
        return listener.run()
    finally:
        robot.close()


def _start_enter_reader(listener: Any, read_line: Callable[[], str]) -> None:
    def loop() -> None:
        while True:
            try:
                read_line()
            except (EOFError, OSError, ValueError):
                return
            listener.toggle()

    threading.Thread(target=loop, name="pupper-push-to-talk", daemon=True).start()
