"""What the lab scripts share: where utterances come from, and how a turn is shown.

Presentation only: parsing, validation, execution and logging are pupper_bt's Pipeline.
"""

import builtins
import sys

import _pupper_path  # noqa: F401
from pupper_bt import TerminalConfirm, printable


def print(*parts, **options):  # noqa: A001 - every line here quotes outside text
    """print() with control characters escaped: transcripts, model answers and server errors
    can carry terminal escape sequences, which must be shown, not obeyed."""
    builtins.print(*(printable(part, keep_newlines=True) for part in parts), **options)


def utterances(argv, prompt="Command> "):
    """Commands from the arguments if any, else from stdin: a prompt when interactive, lines when piped.
    EOF, 'quit' or 'exit' ends it."""
    if argv:
        yield from argv
        return
    interactive = sys.stdin is not None and sys.stdin.isatty()
    if interactive:
        print("Type a command for Pupper (quit or Ctrl+D to end).")
    while True:
        try:
            line = input(prompt) if interactive else sys.stdin.readline()
        except EOFError:
            return
        if not interactive and line == "":
            return
        line = line.strip()
        if line.lower() in ("quit", "exit", "q"):
            return
        if line:
            yield line


# Who answered, as the lab's columns name it: the rule parser is not a language model.
_LABELS = {"rules": "Rule parser", "mock": "Mock parser"}


def label(turn):
    """``LLM`` for a language model's answer, ``Rule parser`` / ``Mock parser`` otherwise."""
    return _LABELS.get(turn.parser, "LLM")


def show_answer(turn, verbose=False):
    """What was heard and answered, as the handout's table writes it (``LLM output: TURN_LEFT,
    SIT``), whatever its format; ``verbose`` adds the model's raw text (the record keeps it as
    ``raw``). Shown before the person is asked anything."""
    from pupper_bt import answer_items

    if turn.transcript is not None:
        print(f"Transcription: {turn.transcript.text}")
    if turn.raw is not None:
        if verbose:
            print(f"Raw {label(turn)} text: {turn.raw.encode('unicode_escape').decode('ascii')}")
        print(f"{label(turn)} output: {', '.join(answer_items(turn.raw)) or '(empty)'}")
    if turn.error:
        print(f"error: {turn.error}", file=sys.stderr)


def show_validated(turn):
    """The plan that will run, after the guard and any confirmation: only that is "validated".
    A refusal's reason is also said on stderr."""
    validated = ", ".join(turn.plan.names)
    refused = f"  (refused: {turn.plan.reason})" if turn.plan.refused and not turn.error else ""
    print(f"Validated commands: {validated}{refused}")
    if refused:
        print(f"refused: {turn.plan.reason}", file=sys.stderr, flush=True)


def decide(pipeline, turn, verbose=False, supervisor=None):
    """Show the answer, ask about (or refuse) a plan the grammar could not verify, show the plan
    that will run: the turn to execute. On the real robot the ``supervisor`` asks about every plan
    first (with its travel and rotation), and that one answer is the confirmation."""
    show_answer(turn, verbose)
    if supervisor is not None:
        turn = supervisor.review(turn)
    turn = pipeline.permit(turn)
    show_validated(turn)
    return turn


def failed(turn):
    """A turn the script should report with a non-zero exit: the robot failed, or the input or a part was bad.
    A refusal (an unsafe request turned into STOP) is the pipeline working, not a failure."""
    return turn.status == "FAILURE" or turn.error is not None


def run_safely(robot, body):
    """``body()`` -> exit code. Ctrl+C -> 130 and a pupper_bt error -> one line and 2; the robot
    is closed (stopped if needed) in every case."""
    from pupper_bt import PupperError

    try:
        return body()
    except KeyboardInterrupt:
        print("\ninterrupted: the robot was stopped", file=sys.stderr)
        return 130
    except PupperError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    finally:
        robot.close()


def supervised(pipeline):
    """On the real robot (``--mode real``): a Supervisor that asks before every plan, or None.
    A real run nobody can answer is refused before the robot is touched (SystemExit 2); then the
    robot is reached at once, so a robot nobody can see is said (PupperError) before anyone types
    or says a command. Call it inside :func:`run_safely`."""
    if getattr(pipeline.robot, "mode", None) != "real":
        return None
    from pupper_bt import NOT_INTERACTIVE, Supervisor

    if not TerminalConfirm.available():
        print(f"error: {NOT_INTERACTIVE}", file=sys.stderr)
        raise SystemExit(2)
    pipeline.confirm = Supervisor.confirmed  # asked once, by the supervisor
    print(f"pupper-v3: {pipeline.robot.config.robot.profile.layout_note()}", file=sys.stderr)
    pipeline.robot.connect()
    return Supervisor(config=pipeline.robot.config)


def run_loop(pipeline, argv, prompt="Command> ", verbose=False):
    """Plan, show and execute each utterance; the exit code is 1 if any turn failed."""

    def body():
        supervisor = supervised(pipeline)
        if TerminalConfirm.available() and pipeline.confirm is None:
            # A person is at the terminal: what the grammar could not verify is shown and asked about
            # once ("I don't know 'possibly' - I understood: SIT. Run SIT? [y/N]", default no).
            pipeline.confirm = TerminalConfirm()
        any_failed = False
        for text in utterances(argv, prompt):
            print(f"User command: {text}")
            turn = decide(pipeline, pipeline.plan_text(text), verbose, supervisor)
            turn = pipeline.execute(turn)
            any_failed |= failed(turn)
            print()
        return 1 if any_failed else 0

    return run_safely(pipeline.robot, body)
