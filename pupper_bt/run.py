"""The command line: ``python -m pupper_bt.run --text "turn left and sit"``.

Input (text, audio file, microphone or tree file) -> parser -> sanitize_commands() -> tree -> backend.
Human output shows each stage in order; ``--json`` prints exactly one JSON object on stdout instead.
Every invocation, whatever its outcome, is appended to the utterance log (see history.py).

Exit codes: 0 the plan ran (or compiled, with --dry-run); 1 the plan failed or was refused;
2 bad usage, input or environment; 130 interrupted (the robot was stopped first).
"""

from __future__ import annotations

import argparse
import json
import logging
import signal
import sys
from pathlib import Path
from typing import Any

from .backends import BACKENDS, make_backend
from .clock import FakeClock, MonotonicClock
from .commands import load_config
from .errors import InputError, PupperError
from .history import append_record
from .karel import KarelPupper
from .parsers import PARSERS, make_parser
from .pipeline import Pipeline, Turn
from .render import render, unicode_tree

__all__ = ["main", "build_arg_parser"]

log = logging.getLogger("pupper_bt")


def build_arg_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m pupper_bt.run",
        description="Tell Pupper what to do. Only validated commands ever reach the robot.",
        epilog='example: python -m pupper_bt.run --text "turn left and sit"',
    )
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument("--text", metavar="TEXT", help='what to do, e.g. "turn left and sit" ("-" reads stdin)')
    source.add_argument("--audio", metavar="FILE.wav", type=Path, help="a recorded spoken command")
    source.add_argument("--record", metavar="SECONDS", type=float, help="record from the microphone (3-5 s)")
    source.add_argument("--tree", metavar="FILE.json", type=Path, help="run a tree file, e.g. trees/greeting.json")
    source.add_argument("--listen", action="store_true",
                        help='listen continuously and act when speech ends; say "stop" to interrupt (see --audio-stream)')
    p.add_argument("--parser", choices=PARSERS, default="auto",
                   help="auto (default): Ollama if reachable at OLLAMA_URL, else the offline rule parser")
    p.add_argument("--backend", choices=BACKENDS, default="mock", help="mock (default) prints; sim simulates; ros2 publishes")
    p.add_argument("--dry-run", action="store_true", help="compile and show the tree; execute nothing")
    p.add_argument("--render", metavar="PATH", type=Path, help="draw the tree to PATH (.dot; .svg/.png need Graphviz)")
    p.add_argument("--config", metavar="FILE", type=Path, help="a commands_config.json to use instead of the packaged one")
    p.add_argument("--json", action="store_true", help="print exactly one JSON object on stdout")
    p.add_argument("--realtime", action="store_true",
                   help="pace mock/sim runs on the wall clock (they run in simulated time by default)")
    llm = p.add_argument_group("language model options")
    llm.add_argument("--prompt", metavar="FILE", type=Path, dest="prompt_path", help="a prompt file instead of the packaged llm_prompt.txt")
    llm.add_argument("--model", help="model name (default: $OLLAMA_MODEL or $OPENAI_MODEL)")
    llm.add_argument("--llm-url", dest="url", help="server URL (default: $OLLAMA_URL or $OPENAI_BASE_URL)")
    llm.add_argument("--api-key", help="API key for an OpenAI-compatible server (default: $OPENAI_API_KEY)")
    voice = p.add_argument_group("voice options")
    voice.add_argument("--whisper-model", metavar="PATH_OR_NAME", help="faster-whisper model (default: $PUPPER_WHISPER_MODEL or bundled tiny.en)")
    from .voice.cli import add_arguments as _listen_arguments  # light: heavy imports are inside listen()

    _listen_arguments(p, p.add_argument_group("listening options"))
    ros = p.add_argument_group("ROS 2 options")
    ros.add_argument("--namespace", default="", help="ROS 2 namespace of the robot to address, e.g. pupper2")
    p.add_argument("--history", metavar="FILE", type=Path, help="utterance log (default: $PUPPER_BT_HISTORY or ~/.local/state/pupper_bt/history.jsonl)")
    p.add_argument("--no-history", action="store_true", help="do not append to the utterance log")
    p.add_argument("-q", "--quiet", action="store_true", help="print only what the robot does")
    p.add_argument("-v", "--verbose", action="count", default=0, help="log more (-vv for debug)")
    return p


class _Printer:
    """Human output on stdout, or nothing (when --json owns stdout); notes always go to stderr."""

    def __init__(self, *, enabled: bool) -> None:
        self.enabled = enabled

    def line(self, text: str = "") -> None:
        if self.enabled:
            print(text, flush=True)

    def field(self, label: str, value: str) -> None:
        self.line(f"{label + ':':<11}{value}")

    @staticmethod
    def note(text: str) -> None:
        print(text, file=sys.stderr, flush=True)


def _echo_to(stream):
    def echo(line: str) -> None:
        try:
            print(line, file=stream, flush=True)
        except BrokenPipeError:  # `| head` closed the pipe: the printout is lost, the run is not
            pass

    return echo


def _raise_interrupt(signum: int, frame: Any) -> None:
    # SIGTERM takes the same path as Ctrl+C, so the executive stops the robot before we exit.
    raise KeyboardInterrupt(f"signal {signum}")


def _read_text(value: str) -> str | bytes:
    """The --text argument, or up to 64 kB of stdin for "-" (cleaned by the pipeline)."""
    if value != "-":
        return value
    data = sys.stdin.buffer.read(64 * 1024 + 1)
    if len(data) > 64 * 1024:
        raise InputError("stdin holds more than 64 kB: say one short command")
    return data


def _choose_parser(args: argparse.Namespace, config, out: _Printer):
    options = {k: getattr(args, k) for k in ("prompt_path", "model", "url", "api_key")}
    options = {k: v for k, v in options.items() if v is not None}
    if args.parser == "auto":
        from .parsers.auto import choose_parser

        parser, note = choose_parser(config=config, **options)
        out.note(note)
        return parser
    return make_parser(args.parser, config=config, **options)


def _show_plan(turn: Turn, out: _Printer) -> None:
    if turn.transcript is not None:
        out.field("heard", f"{turn.transcript.text!r} (confidence {turn.transcript.confidence:.2f})")
    elif turn.input == "text" and turn.text is not None:
        out.field("input", repr(turn.text))
    if turn.parser and turn.parser != "tree":
        out.field("parser", turn.parser)
        if turn.raw is not None:
            out.field("raw", " | ".join(turn.raw.splitlines()) if turn.raw.strip() else "(empty)")
    if turn.error_kind == "parser":
        out.note(f"error: {turn.error}")
    out.field("commands", ", ".join(turn.plan.names))
    if turn.plan.refused:
        out.field("refused", turn.plan.reason)


def _pipeline(args: argparse.Namespace, out: _Printer, ctx: dict) -> Turn:
    config = load_config(args.config)
    simulated = args.backend in ("mock", "sim") and not args.realtime
    clock = FakeClock() if simulated else MonotonicClock()
    options: dict[str, Any] = {}
    if args.backend in ("mock", "sim"):
        # With --json, stdout belongs to the JSON object: the printout goes to stderr.
        options["echo"] = _echo_to(sys.stderr if args.json else sys.stdout)
    if args.backend == "ros2":
        options["namespace"] = args.namespace
    backend = make_backend(args.backend, clock=clock, config=config, **options)
    robot = ctx["robot"] = KarelPupper(backend=backend, clock=clock, config=config)
    history = False if args.no_history else args.history

    name = "plan"
    if args.tree is not None:
        from .treefile import load_tree

        tree = load_tree(args.tree)
        out.field("tree file", f"{args.tree} ({tree.name}: {tree.description})")
        pipeline = ctx["pipeline"] = Pipeline(parser=None, robot=robot, history=history)
        turn = pipeline.plan_commands(tree.plan(), name=tree.name)
        name = tree.name
    elif args.text is not None:
        pipeline = ctx["pipeline"] = Pipeline(
            parser=_choose_parser(args, config, out), robot=robot, history=history)
        turn = pipeline.plan_text(_read_text(args.text))
    else:
        from .speech import Transcriber, record_audio  # lazy: faster-whisper is heavy

        pipeline = ctx["pipeline"] = Pipeline(
            parser=_choose_parser(args, config, out), robot=robot, history=history,
            transcriber=Transcriber(model=args.whisper_model, config=config))
        path = args.audio
        if args.record is not None:
            out.note(f"recording {args.record:g} s from the microphone ...")
            path = record_audio(args.record)
        turn = pipeline.plan_audio(path)

    _show_plan(turn, out)
    root = pipeline.tree(turn, name=name)
    if not args.quiet and turn.error_kind != "input":
        out.line("tree:")
        out.line("  " + unicode_tree(root).replace("\n", "\n  "))
    turn = pipeline.execute(turn, root=root, dry_run=args.dry_run, before_run=lambda: out.line("run:"))
    if turn.report is not None and turn.report.reason:
        out.note(f"{turn.report.status.lower()}: {turn.report.reason}")
    if args.render is not None and turn.error_kind != "input":
        written = render(root, args.render, show_status=turn.report is not None)
        out.note("rendered " + ", ".join(str(p) for p in written))
    return turn


def _listen(args: argparse.Namespace, out: _Printer) -> int:
    """--listen: status lines on stderr, the robot's lines on stdout, --json prints each record."""
    from .voice.cli import listen

    def record(rec: dict) -> None:
        if args.json:
            print(json.dumps({**rec, "backend": args.backend}, ensure_ascii=False), flush=True)

    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        listen(args, status=lambda line: _Printer.note(f"[listen] {line}"), on_record=record,
               echo=_echo_to(sys.stderr if args.json else sys.stdout),
               choose_parser=lambda config: _choose_parser(args, config, out))
    except KeyboardInterrupt:
        _Printer.note("[listen] stopped: the robot was stopped")
        return 130
    except PupperError as exc:
        print(f"error: {exc}", file=sys.stderr, flush=True)
        return 2
    finally:
        signal.signal(signal.SIGTERM, previous)
    return 0


_EXIT = {"SUCCESS": 0, "DRY_RUN": 0, "FAILURE": 1, "REFUSED": 1, "PREEMPTED": 130}


def main(argv: list[str] | None = None) -> int:
    args = build_arg_parser().parse_args(argv)
    logging.basicConfig(
        level=[logging.WARNING, logging.INFO, logging.DEBUG][min(args.verbose, 2)],
        format="%(levelname)s %(name)s: %(message)s",
        stream=sys.stderr,
    )
    human = not args.json
    out = _Printer(enabled=human and not args.quiet)
    if args.listen or args.audio_stream or args.push_to_talk or args.wake_word:
        return _listen(args, out)
    ctx: dict[str, Any] = {"pipeline": None, "robot": None}
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    error: str | None = None
    code = 2
    try:
        turn = _pipeline(args, out, ctx)
        error = turn.error
        code = {"input": 2, "parser": 1}.get(turn.error_kind or "", _EXIT[turn.status])
    except KeyboardInterrupt:
        error, code = "interrupted: the robot was stopped", 130
    except PupperError as exc:
        error, code = str(exc), 2
    finally:
        try:
            if ctx["robot"] is not None:
                ctx["robot"].close()          # the final zero velocity, then release ROS 2
        except KeyboardInterrupt:
            code = 130
        signal.signal(signal.SIGTERM, previous)
    pipeline = ctx["pipeline"]
    if pipeline is not None and pipeline.last_turn is not None:
        record = pipeline.last_turn.record()
        if error and not record["error"]:
            record["error"] = error               # e.g. a render that failed after the run
    else:
        # Failed before anything could be planned (config, tree file, microphone): still logged.
        record = {"input": "tree" if args.tree else "audio" if args.text is None else "text",
                  "text": args.text[:200] if args.text and args.text != "-" else None,
                  "transcript": None, "parser": None, "raw": None, "commands": [], "rejected": [],
                  "reason": None, "status": "REFUSED", "events": [], "outcomes": [], "error": error}
        if not args.no_history:
            append_record(record, args.history)
    record["backend"] = args.backend
    if args.json:
        print(json.dumps(record, ensure_ascii=False), flush=True)
    elif code in (2, 130):
        print(f"error: {error}", file=sys.stderr, flush=True)
    if human and not args.quiet and code in (0, 1) and record["status"]:
        print(f"{'result:':<11}{record['status']}", flush=True)
    return code


if __name__ == "__main__":
    sys.exit(main())
