"""The command line: ``python -m pupper_bt.run --text "turn left and sit"``.

Input (text, audio file, microphone or tree file) -> parser -> sanitize_commands() -> tree -> backend.
Human output shows each stage in order; ``--json`` prints exactly one JSON object on stdout instead.
Every invocation, whatever its outcome, is appended to the utterance log (see history.py).

Exit codes: 0 the plan ran (or compiled, with --dry-run); 1 the plan failed or was refused;
2 bad usage, input or environment (an utterance log that cannot be written included); 130
interrupted by SIGINT, SIGTERM or SIGHUP (the robot was stopped first; see signals.py).
Everything printed that came from outside (input, model answers, server errors, file names) goes
through terminal.printable(), so no escape sequence reaches the terminal.
"""

from __future__ import annotations

import argparse
import dataclasses
import gc
import json
import logging
import sys
from typing import Any

# Importing the CLI's modules makes tens of thousands of objects that live as long as the
# process: the cycle collector would walk them again and again on the way, a tenth of a start
# (bench/bench_startup.py). It is off for the imports only, and back on whatever they raise; what
# they made is then frozen (gc.freeze), out of the collector's generations: else its first
# collections after the imports walk all of it twice on the way to the oldest (20-40 ms).
_COLLECTING = gc.isenabled()
gc.disable()
try:
    from .backends import make_backend
    from .cli_args import build_arg_parser, llm_timeout
    from .clock import FakeClock, MonotonicClock
    from .commands import load_config
    from .confirm import TerminalConfirm
    from .errors import HistoryError, InputError, PupperError
    from .hints import accept_flags
    from .history import append_record, check_history, new_record_id, utterance_record
    from .karel import KarelPupper
    from .parsers import make_parser
    from .pipeline import Pipeline, Turn
    from .render import graphviz_available, render, unicode_tree
    from .signals import INTERRUPTED_EXIT_CODE, StopSignals
    from .supervise import Supervisor, check_real_run, real_robot_only
    from .terminal import EscapingFormatter, error_line, printable
finally:
    gc.freeze()  # what the imports made lives as long as the process: no collection walks it
    if _COLLECTING:
        gc.enable()

__all__ = ["main", "build_arg_parser"]

log = logging.getLogger("pupper_bt")


class _Printer:
    """Human output on stdout, or nothing (when --json owns stdout); notes always go to stderr.
    Every line is passed through printable(): much of it quotes text from outside."""

    def __init__(self, *, enabled: bool) -> None:
        self.enabled = enabled

    def line(self, text: str = "") -> None:
        if self.enabled:
            print(printable(text, keep_newlines=True), flush=True)

    def field(self, label: str, value: str) -> None:
        self.line(f"{label + ':':<11}{printable(value)}")

    @staticmethod
    def note(text: str) -> None:
        print(printable(text, keep_newlines=True), file=sys.stderr, flush=True)


def _echo_to(stream):
    def echo(line: str) -> None:
        try:
            print(printable(line), file=stream, flush=True)
        except BrokenPipeError:  # `| head` closed the pipe: the printout is lost, the run is not
            pass

    return echo


def _read_text(value: str) -> str | bytes:
    """The --text argument, or up to 64 kB of stdin for "-" (cleaned by the pipeline)."""
    if value != "-":
        return value
    data = sys.stdin.buffer.read(64 * 1024 + 1)
    if len(data) > 64 * 1024:
        raise InputError("stdin holds more than 64 kB: say one short command")
    return data


def _with_deadline(parser, args: argparse.Namespace, out: _Printer):
    """Give a language-model parser's HTTP client the total deadline and a progress line."""
    http = getattr(parser, "http", None)
    if http is None or not dataclasses.is_dataclass(http):
        return parser
    changes: dict[str, Any] = {"on_waiting": lambda message: out.note(message)}
    timeout = llm_timeout(args)
    if timeout is not None:
        changes["deadline_s"] = timeout
    parser.http = dataclasses.replace(http, **changes)
    return parser


def _choose_parser(args: argparse.Namespace, config, out: _Printer):
    options = {k: getattr(args, k) for k in ("prompt_path", "model", "url", "api_key")}
    options = {k: v for k, v in options.items() if v is not None}
    if args.parser == "auto":  # the cascade: the model (if any) is chosen on first need
        return make_parser("auto", config=config,
                           prepare_model=lambda model: _with_deadline(model, args, out), **options)
    return _with_deadline(make_parser(args.parser, config=config, **options), args, out)


def _show_answer(turn: Turn, out: _Printer) -> None:
    """What was heard and answered: shown before anything is asked or run."""
    if turn.transcript is not None:
        out.field("heard", f"{turn.transcript.text!r} (confidence {turn.transcript.confidence:.2f})")
    elif turn.input == "text" and turn.text is not None:
        out.field("input", repr(turn.text))
    if turn.parser and turn.parser != "tree":
        out.field("parser", turn.parser)
        if turn.raw is not None:
            out.field("raw", " | ".join(turn.raw.splitlines()) if turn.raw.strip() else "(empty)")
    if turn.error_kind == "parser":
        out.note(f"error: {error_line(turn.error)}")
    record = turn.record()
    if record.get("corrections"):
        out.field("corrected", ", ".join(f"{k!r} -> {v!r}" for k, v in record["corrections"].items()))
    if record.get("model_plan") is not None and record.get("rule_plan") is not None \
            and record["model_plan"] != record["rule_plan"]:
        out.field("rules", ", ".join(record["rule_plan"]) or "(nothing)")
        out.field("model", ", ".join(record["model_plan"]))


def _show_plan(turn: Turn, out: _Printer) -> None:
    """The plan that will run (after any confirmation); a refusal's reason goes to stderr."""
    out.field("commands", ", ".join(turn.plan.names))
    if turn.plan.refused and turn.error_kind not in ("input", "parser"):
        out.note(f"refused: {error_line(turn.plan.reason)}")
    elif turn.needs_confirmation:  # --dry-run: nobody is asked, nothing runs
        out.field("unverified", turn.decision.question)


def _pipeline(args: argparse.Namespace, out: _Printer, ctx: dict) -> Turn:
    if args.render is not None and args.render.suffix.lower() in (".svg", ".png") and (
            not graphviz_available()):
        # Checked before anything moves: a run that cannot produce its picture is a usage error.
        raise InputError(f"--render {args.render.name} needs Graphviz's `dot`, which is not "
                         "installed: apt-get install graphviz, or render to a .dot path")
    if not args.no_history:
        check_history(args.history)  # before anything moves: no motion without its record
    llm_timeout(args)  # a bad $PUPPER_LLM_TIMEOUT is a usage error, before any parser exists
    real = args.backend == "pupper-v3"
    if real:
        check_real_run(allow_unverified=args.allow_unverified, interactive=args.dry_run or (
            TerminalConfirm.available() and args.text != "-"))
    config = load_config(args.config)
    if real:
        config = config.for_robot("pupper-v3")
        out.note(f"pupper-v3: {config.robot.profile.layout_note()}")
    if args.plot is not None:
        from .plot import check_plot

        check_plot(args.plot, backend=args.backend)   # a bad --plot fails before anything moves
    simulated = args.backend in ("mock", "sim") and not args.realtime
    clock = FakeClock() if simulated else MonotonicClock()
    options: dict[str, Any] = {}
    if args.backend in ("mock", "sim", "pupper-v3"):
        # With --json, stdout belongs to the JSON object: the printout goes to stderr.
        options["echo"] = _echo_to(sys.stderr if args.json else sys.stdout)
    if args.backend == "ros2":
        options["namespace"] = args.namespace
    backend = make_backend(args.backend, clock=clock, config=config, **options)
    if real and not args.dry_run:
        backend.connect()  # a robot that is not visible is said before anyone is asked anything
    robot = ctx["robot"] = KarelPupper(backend=backend, clock=clock, config=config)
    history = False if args.no_history else args.history
    # An unverified plan is shown and asked about when a person is at the terminal; otherwise it
    # is refused unless --allow-unverified.
    safety: dict[str, Any] = {"allow_unverified": args.allow_unverified}
    if TerminalConfirm.available() and args.text != "-":
        safety["confirm"] = TerminalConfirm()
    if real:  # asked once, by the supervisor, for every plan (see supervise.py)
        safety["confirm"] = Supervisor.confirmed

    name = "plan"
    if args.tree is not None:
        from .treefile import load_tree, tree_path

        tree = load_tree(tree_path(args.tree), config=config)
        out.field("tree file", f"{args.tree} ({tree.name}: {tree.description})")
        pipeline = ctx["pipeline"] = Pipeline(parser=None, robot=robot, history=history)
        turn = pipeline.plan_commands(tree.plan(), name=tree.name)
        name = tree.name
    elif args.text is not None:
        pipeline = ctx["pipeline"] = Pipeline(
            parser=_choose_parser(args, config, out), robot=robot, history=history, **safety)
        turn = pipeline.plan_text(_read_text(args.text))
    else:
        from .speech import Transcriber, record_audio  # lazy: faster-whisper is heavy

        pipeline = ctx["pipeline"] = Pipeline(
            parser=_choose_parser(args, config, out), robot=robot, history=history,
            transcriber=Transcriber(model=args.whisper_model, config=config), **safety)
        path = args.audio
        if args.record is not None:
            out.note(f"recording {args.record:g} s from the microphone ...")
            path = record_audio(args.record)
            out.note(f"recorded {path} (kept: replay it with --audio {path})")
        turn = pipeline.plan_audio(path)

    note = turn.decision.note if turn.decision is not None else None
    if note:
        out.note(note)
    recorder = None
    if args.plot is not None and not args.dry_run and turn.error_kind != "input":
        from .plot import PathRecorder

        recorder = PathRecorder(backend, clock=clock)
        recorder.begin()
    _show_answer(turn, out)
    if real and not args.dry_run:
        turn = Supervisor(config=config).review(turn)  # every plan, with its budget
    if not args.dry_run:
        turn = pipeline.permit(turn)  # a plan the grammar could not verify: asked once, or refused
    _show_plan(turn, out)
    root = pipeline.tree(turn, name=name)
    if not args.quiet and turn.error_kind != "input":
        out.line("tree:")
        out.line("  " + unicode_tree(root).replace("\n", "\n  "))
    turn = pipeline.execute(turn, root=root, dry_run=args.dry_run, before_run=lambda: out.line("run:"))
    if turn.report is not None and turn.report.reason:
        out.note(error_line(f"{turn.report.status.lower()}: {turn.report.reason}"))
    if recorder is not None and turn.report is not None:
        from .plot import plot_path

        out.note(f"plot written to {plot_path(recorder.segments(), args.plot)}")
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

    try:  # main() has installed the stop signals: SIGINT/SIGTERM/SIGHUP end listening as Ctrl+C
        listen(args, status=lambda line: _Printer.note(f"[listen] {line}"), on_record=record,
               echo=_echo_to(sys.stderr if args.json else sys.stdout),
               choose_parser=lambda config: _choose_parser(args, config, out))
    except KeyboardInterrupt:
        _Printer.note("[listen] stopped: the robot was stopped")
        return 130
    except PupperError as exc:
        print(f"error: {error_line(str(exc))}", file=sys.stderr, flush=True)
        return 2
    return 0


_EXIT = {"SUCCESS": 0, "DRY_RUN": 0, "FAILURE": 1, "REFUSED": 1, "PREEMPTED": 130}


def _setup_output(verbose: int) -> None:
    # Undecodable bytes in argv become lone surrogates: print them as escapes, never crash.
    for stream in (sys.stdout, sys.stderr):
        reconfigure = getattr(stream, "reconfigure", None)
        if callable(reconfigure):
            try:
                reconfigure(errors="backslashreplace")
            except (ValueError, OSError):
                pass
    logging.basicConfig(
        level=[logging.WARNING, logging.INFO, logging.DEBUG][min(verbose, 2)],
        format="%(levelname)s %(name)s: %(message)s",
        stream=sys.stderr,
    )
    for handler in logging.getLogger().handlers:
        if isinstance(handler.formatter, logging.Formatter) and not isinstance(
                handler.formatter, EscapingFormatter):
            handler.setFormatter(EscapingFormatter(handler.formatter._fmt))


def main(argv: list[str] | None = None, *, restore_signals: bool | None = None) -> int:
    """Run the CLI; return the exit code.

    SIGINT, SIGTERM and SIGHUP are handled from the very start (see signals.py), even if the
    process inherited them ignored. ``restore_signals`` (default: only when ``argv`` is given,
    i.e. called from Python rather than as the program) puts the previous handlers back at the
    end; otherwise the program ignores late signals while it exits.
    """
    signals = StopSignals().install()
    try:
        return _main(argv, signals)
    except KeyboardInterrupt:  # a signal before the pipeline existed (argument parsing, imports)
        signals.begin_stopping()
        print("error: interrupted before anything ran", file=sys.stderr, flush=True)
        return INTERRUPTED_EXIT_CODE
    finally:
        signals.begin_stopping()
        if restore_signals if restore_signals is not None else argv is not None:
            signals.restore()
        else:
            signals.ignore()


def _main(argv: list[str] | None, signals: StopSignals) -> int:
    arg_parser = build_arg_parser()
    args = arg_parser.parse_args(argv)
    accept_flags(arg_parser)  # library hints may name these flags, and no others
    _setup_output(args.verbose)
    human = not args.json
    out = _Printer(enabled=human and not args.quiet)
    listening = (args.listen or args.audio_stream or args.push_to_talk or args.wake_word
                 or args.max_command_age is not None)
    if args.emergency_stop or (listening and args.backend == "pupper-v3"):
        return real_robot_only(backend=args.backend, emergency_stop=args.emergency_stop,
                               config_path=args.config)
    if listening:
        return _listen(args, out)
    ctx: dict[str, Any] = {"pipeline": None, "robot": None}
    error: str | None = None
    code = 2
    logged = False
    try:
        turn = _pipeline(args, out, ctx)
        error = turn.error
        code = {"input": 2, "parser": 1}.get(turn.error_kind or "", _EXIT[turn.status])
    except KeyboardInterrupt:
        error, code = "interrupted: the robot was stopped", INTERRUPTED_EXIT_CODE
    except HistoryError as exc:
        error, code, logged = str(exc), 2, True  # nothing moved, and there is nowhere to log it
    except PupperError as exc:
        error, code = str(exc), 2
    finally:
        # From here on a signal is recorded, never raised: the STOP and the record must go out.
        signals.begin_stopping()
        try:
            if ctx["robot"] is not None:
                ctx["robot"].close()          # the final zero velocity, then release ROS 2
        except Exception as exc:  # never lose the record over a failed close
            log.warning("closing the backend failed: %s", exc)
    if signals.interrupted:
        code = INTERRUPTED_EXIT_CODE
        error = error or "interrupted: the robot was stopped"
    pipeline = ctx["pipeline"]
    if pipeline is not None and pipeline.last_turn is not None:
        record = pipeline.last_turn.record()
        if record["status"] == "PREEMPTED" and not record["events"] and ctx["robot"] is not None:
            record["events"] = list(ctx["robot"].events_this_run)  # as the log has them
        if error and not record["error"]:
            record["error"] = error               # e.g. a render that failed after the run
    else:
        # Failed before anything could be planned (config, tree file, microphone): still logged.
        record = utterance_record(
            input="tree" if args.tree else "audio" if args.text is None else "text",
            text=args.text[:200] if args.text and args.text != "-" else None,
            status="PREEMPTED" if code == INTERRUPTED_EXIT_CODE else "REFUSED", error=error,
            id=new_record_id())
        if not args.no_history and not logged:
            append_record(record, args.history)
    if signals.received:
        record["signals"] = list(signals.received)
    record["backend"] = args.backend
    if args.json:
        print(json.dumps(record, ensure_ascii=False), flush=True)
    elif code in (2, INTERRUPTED_EXIT_CODE):
        print(f"error: {error_line(error)}", file=sys.stderr, flush=True)
    if human and not args.quiet and code in (0, 1) and record["status"]:
        print(f"{'result:':<11}{record['status']}", flush=True)
    return code


if __name__ == "__main__":
    sys.exit(main())
