"""The lab's report tables, generated from real runs: ``python -m pupper_bt.evaluate --cases FILE.csv``
(the launcher is :mod:`pupper_bt.evaluate.__main__`; the voice and simulator tables are in
:mod:`pupper_bt.evaluate.live`).

A case file is a CSV with the header ``command,expected`` (expected: space-separated command names).
Each command is given to the mock parser and to the "real LLM" parser through the same safety guard
as every front end (:class:`~pupper_bt.pipeline.Pipeline`): the LLM column is the model's own
answer, the "Validated commands" column is the guard's decision (with the reason of a refusal),
and a robot is moved only for what the guard allowed. An evaluation is not interactive, so a plan
the grammar could not verify is refused there, as in any script. The comparison table says
whether each parser's own answer was right, with accuracy per parser at the bottom. ``--voice`` adds the spoken table (speech synthesized with
espeak-ng, or wav files named after the cases); ``--backend ros2`` adds what the ROS 2 simulator did.

A run never invents a result: when a parser cannot answer, its cell says so and the case is not
counted for that parser. Every table says which parser, model, server URL and backend made it, and
when. A run in which the model failed never replaces a table: it is written beside it
(``parser_comparison.incomplete.md``), and when the model failed on every row the exit code is 1.
``--voice`` also writes ``real_robot.md``, the handout's real-robot table, its last column pre-filled
with what was sent for the student to correct with what the robot did.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Callable, Sequence

from ..backends.mock import MockBackend
from ..clock import FakeClock
from ..commands import CommandConfig, load_config
from ..errors import InputError, PupperError
from ..karel import KarelPupper
from ..parsers.base import Parser
from ..pipeline import Pipeline, Turn
from ..sanitize import Plan, answer_items

__all__ = [
    "Case", "Answer", "TextRow", "VoiceRow", "load_cases", "ask", "evaluate_text", "evaluate_voice",
    "text_table", "voice_table", "real_robot_table", "run_header", "mock_output", "DEFAULT_CASES",
    "SPOKEN_CASES", "evaluation_pipeline", "EVALUATION_HINT",
]

DEFAULT_CASES = Path(str(resources.files("pupper_bt") / "data" / "lab_cases.csv"))
SPOKEN_CASES = Path(str(resources.files("pupper_bt") / "data" / "spoken_cases.csv"))
# After this many failures in a row the server is taken as down: the rest are marked, not asked.
_GIVE_UP_AFTER = 3
#: Why an evaluation refuses a plan the grammar could not verify: nobody is asked in a table run.
EVALUATION_HINT = "an evaluation asks nobody; try it in run_sim_llm_pipeline.py at a terminal"


@dataclass(frozen=True)
class Case:
    command: str
    expected: tuple[str, ...]


@dataclass(frozen=True)
class Answer:
    """What one parser made of one command, and what the guard let run.

    ``commands`` is the parser's own answer, checked for form only (what its accuracy is
    measured on); ``turn`` is the guard's decision as a non-interactive front end gets it (a
    plan the grammar could not verify is refused): the only plan a robot may be given.
    ``commands`` and ``turn`` are None when the parser could not answer (``error`` says why).
    """

    parser: str
    raw: str | None
    commands: tuple[str, ...] | None
    error: str | None = None
    turn: Turn | None = None

    @property
    def cell(self) -> str:
        if self.commands is None:
            return f"({self.error})"
        return ", ".join(self.commands)

    @property
    def validated(self) -> Plan:
        """The plan the guard allowed (``[STOP]`` with its reason when it allowed nothing)."""
        if self.turn is None:
            return Plan.stop(self.error or "not understood")
        return self.turn.plan

    @property
    def validated_cell(self) -> str:
        """The "Validated commands" cell: the guard's plan, and the reason of a refusal."""
        plan = self.validated
        names = ", ".join(plan.names)
        return f"{names} (refused: {plan.reason})" if plan.refused else names

    @property
    def output(self) -> str:
        """The parser's own answer as the lab's tables write it: ``TURN_LEFT, SIT`` (even from JSON)."""
        if self.raw is None:
            return f"({self.error})"
        return ", ".join(answer_items(self.raw)) or "(empty)"


@dataclass(frozen=True)
class TextRow:
    case: Case
    mock: Answer
    llm: Answer

    def correct(self, answer: Answer) -> bool | None:
        return None if answer.commands is None else answer.commands == self.case.expected


@dataclass(frozen=True)
class VoiceRow:
    case: Case
    transcription: str | None
    llm: Answer
    mock_output: str
    simulator: str | None = None
    extra: dict = field(default_factory=dict)


def load_cases(path: str | Path, *, config: CommandConfig | None = None) -> list[Case]:
    """Read a case file; InputError names the line of any bad row.

    ``expected`` is command names separated by spaces or commas (``TURN_LEFT SIT`` or the lab
    table's own ``TURN_LEFT, SIT``), each enabled in ``config`` (the packaged one when None).
    """
    config = config if config is not None else load_config()
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot read case file {path}: {exc.strerror or exc}") from exc
    reader = csv.DictReader(io.StringIO(text))
    if reader.fieldnames is None or [f.strip() for f in reader.fieldnames[:2]] != ["command", "expected"]:
        raise InputError(f"case file {path} must start with the header row: command,expected")
    cases = []
    for line, row in enumerate(reader, start=2):
        command = (row.get("command") or "").strip()
        names = (row.get("expected") or "").replace(",", " ").split()
        try:
            expected = Plan.of(names, config=config).names
        except ValueError as exc:
            raise InputError(f"{path}:{line}: expected {' '.join(names)!r} is not allowed commands ({exc})") from exc
        if not command or not expected:
            raise InputError(f"{path}:{line}: each row needs a command and its expected commands")
        cases.append(Case(command, tuple(expected)))
    if not cases:
        raise InputError(f"case file {path} has no cases")
    return cases


def evaluation_pipeline(parser: Parser | None, *, config: CommandConfig,
                        robot: KarelPupper | None = None) -> Pipeline:
    """The pipeline an evaluation plans (and runs) with: the guard of every front end, no
    confirmation (nobody is asked), no utterance log; a silent mock robot unless ``robot``."""
    if robot is None:
        clock = FakeClock()
        robot = KarelPupper(backend=MockBackend(clock=clock, config=config, echo=None),
                            clock=clock, config=config)
    return Pipeline(parser=parser, robot=robot, history=False, unverified_hint=EVALUATION_HINT)


def _own_answer(turn: Turn) -> tuple[str, ...]:
    """The answering parser's own plan, checked for form: the model's (STOP when it named
    anything not allowed), or the rules' reading (STOP when they refused)."""
    decision = turn.decision
    if decision is None:
        return tuple(turn.plan.names)
    if decision.stage == "rules" and decision.reading is not None:
        return tuple(decision.reading.names)
    return decision.model_plan if decision.model_plan is not None else ("STOP",)


def ask(pipeline: Pipeline, text: str, *, transcript: object = None) -> Answer:
    """One command through ``pipeline``'s parser and guard (nothing runs); a parser failure
    becomes an error cell."""
    name = pipeline.parser_name or "parser"
    turn = pipeline.plan_text(text, input="audio" if transcript is not None else "text",
                              transcript=transcript)
    if turn.error_kind == "parser":
        return Answer(name, None, None, f"{name} failed: {turn.error}")
    if turn.error_kind == "input":
        return Answer(name, None, None, turn.error)
    return Answer(name, turn.raw, _own_answer(turn), turn=pipeline.permit(turn))


class _Asker:
    """Asks a parser case after case, but stops asking a server that keeps failing."""

    def __init__(self, pipeline: Pipeline) -> None:
        self.pipeline, self.failures = pipeline, 0

    def __call__(self, text: str, *, transcript: object = None) -> Answer:
        name = self.pipeline.parser_name or "parser"
        if self.failures >= _GIVE_UP_AFTER:
            return Answer(name, None, None, f"not asked: {name} failed {self.failures} times in a row")
        answer = ask(self.pipeline, text, transcript=transcript)
        self.failures = self.failures + 1 if answer.error else 0
        return answer


def evaluate_text(cases: Sequence[Case], *, mock: Parser, llm: Parser, config: CommandConfig) -> list[TextRow]:
    ask_mock = _Asker(evaluation_pipeline(mock, config=config))
    ask_llm = _Asker(evaluation_pipeline(llm, config=config))
    return [TextRow(case, ask_mock(case.command), ask_llm(case.command)) for case in cases]


def run_on(pipeline: Pipeline, answer: Answer, *, name: str = "evaluation") -> Turn:
    """Run what the guard allowed for ``answer`` on ``pipeline``'s robot (a refusal runs its
    STOP); nothing else is ever sent."""
    turn = answer.turn
    if turn is None:
        turn = pipeline.plan_commands(answer.validated, name=name, input="evaluation")
    return pipeline.execute(turn)


def mock_output(commands: Sequence[str] | Plan, *, config: CommandConfig) -> str:
    """What the mock robot prints for a plan the guard allowed, joined with " / "."""
    lines: list[str] = []
    clock = FakeClock()
    robot = KarelPupper(backend=MockBackend(clock=clock, config=config, echo=lines.append),
                        clock=clock, config=config)
    plan = commands if isinstance(commands, Plan) else Plan.of(commands, config=config)
    pipeline = evaluation_pipeline(None, config=config, robot=robot)
    pipeline.execute(pipeline.plan_commands(plan, name="evaluation", input="evaluation"))
    return " / ".join(lines)


def _md(cell: str) -> str:
    return cell.replace("|", "\\|").replace("\n", " ")


def _accuracy(label: str, verdicts: list[bool | None]) -> str:
    measured = [v for v in verdicts if v is not None]
    if not measured:
        return f"{label}: not measured (no answers)"
    right = sum(measured)
    skipped = f", {len(verdicts) - len(measured)} not answered" if len(measured) < len(verdicts) else ""
    return f"{label}: {right}/{len(measured)} correct ({100 * right / len(measured):.0f}%){skipped}"


def text_table(rows: Sequence[TextRow]) -> tuple[str, list[list[str]], list[str]]:
    """(markdown, csv rows, accuracy lines) for the lab's parser comparison table."""
    llm_name = rows[0].llm.parser if rows else "llm"
    header = ["User command", "Mock parser output", f"Real LLM output ({llm_name})", "Expected output", "Correct?"]
    body = []
    for row in rows:
        verdict = row.correct(row.llm)
        body.append([row.case.command, row.mock.output, row.llm.output, ", ".join(row.case.expected),
                     "n/a" if verdict is None else ("yes" if verdict else "no")])
    accuracy = [
        _accuracy("Mock parser", [r.correct(r.mock) for r in rows]),
        _accuracy(f"Real LLM ({llm_name})", [r.correct(r.llm) for r in rows]),
    ]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_md(c) for c in r) + " |" for r in body]
    markdown = "\n".join(lines) + "\n\n" + "\n".join(f"- {a}" for a in accuracy) + "\n"
    return markdown, [header, *body], accuracy


def voice_table(rows: Sequence[VoiceRow]) -> tuple[str, list[list[str]], list[str]]:
    with_sim = any(r.simulator is not None for r in rows)
    header = ["Spoken command", "Transcription", "LLM output", "Validated commands", "Mock output"]
    if with_sim:
        header.append("Simulator behavior")
    body = []
    for row in rows:
        cells = [row.case.command, row.transcription if row.transcription is not None else "(no transcription)",
                 row.llm.output, row.llm.validated_cell, row.mock_output]
        if with_sim:
            cells.append(row.simulator or "")
        body.append(cells)
    verdicts = [None if r.llm.commands is None else r.llm.commands == r.case.expected for r in rows]
    accuracy = [_accuracy("Spoken commands", verdicts)]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_md(c) for c in r) + " |" for r in body]
    markdown = "\n".join(lines) + "\n\n" + "\n".join(f"- {a}" for a in accuracy) + "\n"
    return markdown, [header, *body], accuracy


def evaluate_voice(
    cases: Sequence[Case],
    *,
    llm: Parser,
    config: CommandConfig,
    transcribe: Callable[[Path], "object"],
    wav_for: Callable[[Case], Path],
    simulate: Callable[[Answer], str] | None = None,
) -> list[VoiceRow]:
    """Each case spoken (``wav_for``), transcribed, parsed by ``llm`` through the guard, and what
    the guard allowed run on the mock (and, with ``simulate``, on a simulator).

    ``transcribe(path)`` returns a Transcript (``text``, ``understood``); audio that was not understood
    is a STOP, as in the CLI, never a guess.
    """
    asker = _Asker(evaluation_pipeline(llm, config=config))
    rows = []
    for case in cases:
        try:
            transcript = transcribe(wav_for(case))
        except PupperError as exc:
            rows.append(VoiceRow(case, None, Answer(llm.name, None, None, str(exc)), mock_output(["STOP"], config=config)))
            continue
        if not getattr(transcript, "understood", True):
            answer = Answer(llm.name, None, ("STOP",), "didn't catch that")
        else:
            answer = asker(transcript.text)
        rows.append(VoiceRow(case, transcript.text, answer, mock_output(answer.validated, config=config),
                             simulate(answer) if simulate else None))
    return rows


def real_robot_table(voice_rows: Sequence[Sequence[str]]) -> tuple[str, list[list[str]]]:
    """The handout's real-robot table from the voice table's rows (header first).

    "Real robot behavior" is for the student to fill in while watching the robot; it starts out
    saying what was sent, so an empty cell never passes for an observation.
    """
    header = ["Spoken command", "Transcription", "LLM output", "Validated commands", "Real robot behavior"]
    if not voice_rows:
        return "", [header]
    index = {name: i for i, name in enumerate(voice_rows[0])}
    body = []
    for row in voice_rows[1:]:
        validated = row[index["Validated commands"]]
        sent = validated.split(" (refused: ", 1)[0]  # the commands, without the refusal's reason
        body.append([row[index["Spoken command"]], row[index["Transcription"]], row[index["LLM output"]],
                     validated, f"sent {sent} (replace with what the robot did)"])
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_md(c) for c in r) + " |" for r in body]
    return "\n".join(lines) + "\n", [header, *body]


def run_header(llm: Parser, *, backend: str, cases: Path, date: str) -> str:
    """What made a table: parser, model, server URL, backend, case file and date (markdown list)."""
    model = getattr(llm, "model", None) or "(none: offline parser)"
    url = getattr(llm, "url", None) or "(none: runs in-process)"
    return (f"- Parser: {llm.name} (baseline: mock)\n- Model: {model}\n- Server URL: {url}\n"
            f"- Backend: {backend}\n- Cases: {cases}\n- Date: {date}\n\n")
