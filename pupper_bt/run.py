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
from .compiler import LanguageToTree, build_tree, clean_utterance
from .errors import ParserError, PupperError, InputError
from .executive import Executive
from .history import append_record
from .parsers import PARSERS, make_parser
from .render import render, unicode_tree
from .sanitize import Plan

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


def _read_text(value: str) -> str:
    """The --text argument (or stdin for "-"), cleaned; InputError before any parser sees it."""
    if value != "-":
        return clean_utterance(value)
    data = sys.stdin.buffer.read(64 * 1024 + 1)
    if len(data) > 64 * 1024:
        raise InputError("stdin holds more than 64 kB: say one short command")
    return clean_utterance(data)


def _transcribe(args: argparse.Namespace, config, record: dict, out: _Printer) -> tuple[str, Plan | None]:
    """Speech to text. Returns (text, None), or (heard text, a STOP plan) when nothing usable was heard."""
    from .speech import Transcriber, record_audio  # lazy: faster-whisper is heavy

    path = args.audio
    if args.record is not None:
        out.note(f"recording {args.record:g} s from the microphone ...")
        path = record_audio(args.record)
    transcript = Transcriber(model=args.whisper_model, config=config).transcribe(path)
    record["transcript"] = {
        "text": transcript.text,
        "confidence": round(transcript.confidence, 3),
        "language": transcript.language,
        "duration_s": round(transcript.duration_s, 3),
        "audio": str(path),
    }
    out.field("heard", f"{transcript.text!r} (confidence {transcript.confidence:.2f})")
    if not transcript.understood:
        return transcript.text, Plan.stop("didn't catch that: speak clearly and try again, or use --text")
    return transcript.text, None


def _choose_parser(args: argparse.Namespace, config, out: _Printer):
    options = {k: getattr(args, k) for k in ("prompt_path", "model", "url", "api_key")}
    options = {k: v for k, v in options.items() if v is not None}
    if args.parser == "auto":
        from .parsers.auto import choose_parser

        parser, note = choose_parser(config=config, **options)
        out.note(note)
        return parser
    return make_parser(args.parser, config=config, **options)


def _execute(args, root, backend, clock, record: dict, out: _Printer) -> str:
    backend.connect()
    out.line("run:")
    executive = Executive(backend=backend, clock=clock)
    try:
        report = executive.run(root)
    finally:
        record["events"] = list(backend.events)
        backend.close()
    record["outcomes"] = [
        {"command": o.command.value, "status": o.status, "reason": o.reason, "elapsed_s": round(o.elapsed_s, 3)}
        for o in report.outcomes
    ]
    describe = getattr(backend, "describe", None)
    if callable(describe):
        record.update(describe())
    if report.reason:
        record["reason"] = record.get("reason") or report.reason
        out.note(f"{report.status.lower()}: {report.reason}")
    return report.status


def _pipeline(args: argparse.Namespace, record: dict, out: _Printer) -> str:
    config = load_config(args.config)
    simulated = args.backend in ("mock", "sim") and not args.realtime
    clock = FakeClock() if simulated else MonotonicClock()
    options: dict[str, Any] = {}
    if args.backend == "mock":
        # With --json, stdout belongs to the JSON object: the printout goes to stderr.
        options["echo"] = _echo_to(sys.stderr if args.json else sys.stdout)
    if args.backend == "ros2":
        options["namespace"] = args.namespace
    backend = make_backend(args.backend, clock=clock, config=config, **options)

    tree_name = "plan"
    if args.tree is not None:
        from .treefile import load_tree

        tree = load_tree(args.tree)
        record.update(input="tree", tree=tree.name, parser="tree")
        out.field("tree file", f"{args.tree} ({tree.name}: {tree.description})")
        plan = tree.plan()
        tree_name = tree.name
    else:
        plan = None
        if args.text is not None:
            # Recorded before cleaning, so even refused input leaves a trace (bounded in size).
            record["text"] = args.text[:200] if args.text != "-" else None
            text = _read_text(args.text)
        else:
            record["input"] = "audio"
            text, plan = _transcribe(args, config, record, out)
        record["text"] = text
        if args.text is not None:
            out.field("input", repr(text))
        if plan is None:
            parser = _choose_parser(args, config, out)
            record["parser"] = parser.name
            compiler = LanguageToTree(parser=parser, backend=backend, clock=clock, config=config)
            try:
                raw, plan = compiler.plan(text)
                record["raw"] = raw
                out.field("parser", parser.name)
                out.field("raw", " | ".join(raw.splitlines()) if raw.strip() else "(empty)")
            except ParserError as exc:
                record["error"] = str(exc)
                out.note(f"error: {exc}")
                plan = Plan.stop(f"parser failed: {exc}")

    record["commands"] = plan.names
    record["rejected"] = list(plan.rejected)
    record["reason"] = plan.reason
    out.field("commands", ", ".join(plan.names))
    if plan.refused:
        out.field("refused", plan.reason)

    root = build_tree(plan, backend=backend, clock=clock, config=config, name=tree_name)
    if not args.quiet:
        out.line("tree:")
        out.line("  " + unicode_tree(root).replace("\n", "\n  "))

    if args.dry_run:
        status = "REFUSED" if plan.refused else "DRY_RUN"
    else:
        status = _execute(args, root, backend, clock, record, out)
        if plan.refused:
            status = "REFUSED"
    if args.render is not None:
        written = render(root, args.render, show_status=not args.dry_run)
        record["render"] = [str(p) for p in written]
        out.note("rendered " + ", ".join(str(p) for p in written))
    return status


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
    record: dict[str, Any] = {
        "input": "text", "text": None, "transcript": None, "parser": None, "raw": None,
        "commands": [], "rejected": [], "reason": None, "status": None, "events": [],
        "outcomes": [], "backend": args.backend, "error": None,
    }
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    code = 2
    try:
        record["status"] = _pipeline(args, record, out)
        code = 1 if record["error"] else _EXIT[record["status"]]
    except KeyboardInterrupt:
        record["status"] = "PREEMPTED"
        record["error"] = "interrupted: the robot was stopped"
        code = 130
    except PupperError as exc:
        record["status"] = record["status"] or "REFUSED"
        record["error"] = str(exc)
        code = 2
    finally:
        signal.signal(signal.SIGTERM, previous)
        if not args.no_history:
            append_record(record, args.history)
    if args.json:
        print(json.dumps(record, ensure_ascii=False), flush=True)
    elif code == 2 or code == 130:
        print(f"error: {record['error']}", file=sys.stderr, flush=True)
    if human and not args.quiet and code in (0, 1) and record["status"]:
        print(f"{'result:':<11}{record['status']}", flush=True)
    return code


if __name__ == "__main__":
    sys.exit(main())
