"""The lab's report tables, generated from real runs: ``python -m pupper_bt.evaluate --cases FILE.csv``.

A case file is a CSV with the header ``command,expected`` (expected: space-separated command names).
Each command is given to the mock parser and to the "real LLM" parser; both answers go through
``sanitize_commands()``; the table says what each produced and whether the real LLM was right, with
accuracy per parser at the bottom. ``--voice`` adds the spoken table (speech synthesized with
espeak-ng, or wav files named after the cases); ``--backend ros2`` adds what the ROS 2 simulator did.

A run never invents a result: when a parser cannot answer, its cell says so and the case is not
counted for that parser. Every table says which parser, model, server URL and backend made it, and
when. A run in which the model failed never replaces a table: it is written beside it
(``parser_comparison.incomplete.md``), and when the model failed on every row the exit code is 1.
``--voice`` also writes ``real_robot.md``, the handout's real-robot table, its last column pre-filled
with what was sent for the student to correct with what the robot did.
"""

from __future__ import annotations

import argparse
import csv
import io
import sys
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Callable, Sequence

from .backends.mock import MockBackend
from .clock import FakeClock, wall_time_iso
from .commands import CommandConfig, load_config
from .compiler import build_tree, clean_utterance
from .errors import InputError, PupperError
from .executive import Executive
from .parsers import PARSERS, make_parser
from .parsers.base import Parser
from .sanitize import Plan, answer_items, sanitize_commands

__all__ = [
    "Case", "Answer", "TextRow", "VoiceRow", "load_cases", "ask", "evaluate_text", "evaluate_voice",
    "text_table", "voice_table", "real_robot_table", "run_header", "mock_output", "DEFAULT_CASES",
    "SPOKEN_CASES", "main",
]

DEFAULT_CASES = Path(str(resources.files("pupper_bt") / "data" / "lab_cases.csv"))
SPOKEN_CASES = Path(str(resources.files("pupper_bt") / "data" / "spoken_cases.csv"))
DEFAULT_OUT = Path("llm_lab") / "outputs"
# After this many failures in a row the server is taken as down: the rest are marked, not asked.
_GIVE_UP_AFTER = 3


@dataclass(frozen=True)
class Case:
    command: str
    expected: tuple[str, ...]


@dataclass(frozen=True)
class Answer:
    """What one parser made of one command: validated commands, or why there are none."""

    parser: str
    raw: str | None
    commands: tuple[str, ...] | None
    error: str | None = None

    @property
    def cell(self) -> str:
        if self.commands is None:
            return f"({self.error})"
        return ", ".join(self.commands)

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


def ask(parser: Parser, text: str, *, config: CommandConfig) -> Answer:
    """One command through one parser and the sanitizer; a parser failure becomes an error cell."""
    try:
        raw = parser.respond(clean_utterance(text))
    except PupperError as exc:
        return Answer(parser.name, None, None, f"{parser.name} failed: {exc}")
    plan = sanitize_commands(raw, config=config)
    return Answer(parser.name, raw, tuple(plan.names))


class _Asker:
    """Asks a parser case after case, but stops asking a server that keeps failing."""

    def __init__(self, parser: Parser, config: CommandConfig) -> None:
        self.parser, self.config, self.failures, self.last_error = parser, config, 0, ""

    def __call__(self, text: str) -> Answer:
        if self.failures >= _GIVE_UP_AFTER:
            return Answer(self.parser.name, None, None,
                          f"not asked: {self.parser.name} failed {self.failures} times in a row")
        answer = ask(self.parser, text, config=self.config)
        self.failures = self.failures + 1 if answer.error else 0
        return answer


def evaluate_text(cases: Sequence[Case], *, mock: Parser, llm: Parser, config: CommandConfig) -> list[TextRow]:
    ask_mock, ask_llm = _Asker(mock, config), _Asker(llm, config)
    return [TextRow(case, ask_mock(case.command), ask_llm(case.command)) for case in cases]


def mock_output(commands: Sequence[str], *, config: CommandConfig) -> str:
    """What the mock robot prints for validated commands, joined with " / "."""
    lines: list[str] = []
    clock = FakeClock()
    backend = MockBackend(clock=clock, config=config, echo=lines.append)
    Executive(backend=backend, clock=clock).run(build_tree(commands, backend=backend, clock=clock, config=config))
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
        body.append([row.case.command, row.mock.cell, row.llm.cell, ", ".join(row.case.expected),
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
        validated = ", ".join(row.llm.commands) if row.llm.commands is not None else "STOP (not understood)"
        cells = [row.case.command, row.transcription if row.transcription is not None else "(no transcription)",
                 row.llm.output,
                 validated, row.mock_output]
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
    simulate: Callable[[Sequence[str]], str] | None = None,
) -> list[VoiceRow]:
    """Each case spoken (``wav_for``), transcribed, parsed by ``llm``, validated and run on the mock.

    ``transcribe(path)`` returns a Transcript (``text``, ``understood``); audio that was not understood
    is a STOP, as in the CLI, never a guess.
    """
    asker = _Asker(llm, config)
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
        commands = answer.commands if answer.commands is not None else ("STOP",)
        rows.append(VoiceRow(case, transcript.text, answer, mock_output(commands, config=config),
                             simulate(commands) if simulate else None))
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
        body.append([row[index["Spoken command"]], row[index["Transcription"]], row[index["LLM output"]],
                     validated, f"sent {validated} (replace with what the robot did)"])
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_md(c) for c in r) + " |" for r in body]
    return "\n".join(lines) + "\n", [header, *body]


def run_header(llm: Parser, *, backend: str, cases: Path, date: str) -> str:
    """What made a table: parser, model, server URL, backend, case file and date (markdown list)."""
    model = getattr(llm, "model", None) or "(none: offline parser)"
    url = getattr(llm, "url", None) or "(none: runs in-process)"
    return (f"- Parser: {llm.name} (baseline: mock)\n- Model: {model}\n- Server URL: {url}\n"
            f"- Backend: {backend}\n- Cases: {cases}\n- Date: {date}\n\n")


def _llm_failures(rows: Sequence[TextRow]) -> int:
    return sum(1 for row in rows if row.llm.commands is None)


def _write(out_dir: Path, stem: str, markdown: str, rows: list[list[str]], title: str,
           header: str = "", incomplete: bool = False) -> list[Path]:
    out_dir.mkdir(parents=True, exist_ok=True)
    if incomplete:  # never replace a table from a run whose model answered with one that failed
        stem += ".incomplete"
        header = ("**Incomplete: the model failed on some or all rows; the previous table, if any, "
                  "was kept.**\n\n" + header)
    md_path, csv_path = out_dir / f"{stem}.md", out_dir / f"{stem}.csv"
    md_path.write_text(f"# {title}\n\n{header}{markdown}", encoding="utf-8")
    with csv_path.open("w", newline="", encoding="utf-8") as handle:
        csv.writer(handle).writerows(rows)
    return [md_path, csv_path]


def _build_arg_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m pupper_bt.evaluate", description=__doc__.splitlines()[0])
    p.add_argument("--cases", type=Path, default=DEFAULT_CASES, help="CSV with header command,expected")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help="where the tables go (default llm_lab/outputs)")
    p.add_argument("--llm", choices=[n for n in PARSERS if n != "mock"], default="ollama",
                   help="the 'real LLM' parser (default ollama; rules for an offline comparison)")
    p.add_argument("--prompt", type=Path, dest="prompt_path")
    p.add_argument("--model")
    p.add_argument("--llm-url", dest="url")
    p.add_argument("--config", type=Path)
    p.add_argument("--voice", action="store_true", help="add the spoken table (espeak-ng or --wav-dir)")
    p.add_argument("--wav-dir", type=Path, help="wav files named after the cases (e.g. turn_left_and_sit.wav)")
    p.add_argument("--espeak-voice", default="en-us")
    p.add_argument("--whisper-model")
    p.add_argument("--backend", choices=["mock", "sim", "ros2"], default="mock",
                   help="sim (in-process) or ros2 (start python -m pupper_bt.sim first) adds what "
                        "the simulator did, with a path plot per row in OUT/plots/")
    p.add_argument("--namespace", default="")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _build_arg_parser().parse_args(argv)
    try:
        config = load_config(args.config)
        cases = load_cases(args.cases, config=config)
        options = {k: v for k, v in (("prompt_path", args.prompt_path), ("model", args.model),
                                     ("url", args.url)) if v is not None}
        llm = make_parser(args.llm, config=config, **options)
        mock = make_parser("mock", config=config)  # the baseline spots only what the config allows
        header = run_header(llm, backend=args.backend, cases=args.cases, date=wall_time_iso())
        rows = evaluate_text(cases, mock=mock, llm=llm, config=config)
        failures = _llm_failures(rows)
        markdown, table, accuracy = text_table(rows)
        written = _write(args.out, "parser_comparison", markdown, table, "Parser comparison", header,
                         incomplete=failures > 0)
        print(header + markdown)
        if failures == len(rows):
            print(f"error: {llm.name} failed on every row ({rows[-1].llm.error}); the table was written "
                  f"beside the old one as {written[0]}", file=sys.stderr)
            return 1
        if args.voice or args.backend in ("sim", "ros2"):
            from .evaluate_live import run_live_tables  # lazy: speech model, rclpy

            for stem, table_md, table_rows, title in run_live_tables(cases, args=args, llm=llm, config=config):
                bad = any(cell.startswith("(") and "failed" in cell for row in table_rows[1:] for cell in row)
                written += _write(args.out, stem, table_md, table_rows, title, header, incomplete=bad)
                print(table_md)
                if stem == "voice_pipeline":
                    robot_md, robot_rows = real_robot_table(table_rows)
                    written += _write(args.out, "real_robot", robot_md, robot_rows,
                                      "Real robot (fill in the last column under supervision)", header,
                                      incomplete=bad)
    except PupperError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if failures:
        print(f"warning: {llm.name} failed on {failures} of {len(rows)} rows: wrote the tables beside "
              "the old ones (*.incomplete.md)", file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in written), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
