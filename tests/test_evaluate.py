"""The lab's report tables: rows, accuracy lines, honest cells when a parser cannot answer."""

from __future__ import annotations

import csv

import pytest

from pupper_bt import InputError, MockParser, ParserError, load_config
from pupper_bt.evaluate import DEFAULT_CASES, Case, evaluate_text, load_cases, mock_output, text_table
from pupper_bt.evaluate.__main__ import main
from tests.fakes import ScriptedParser


class Flaky:
    name = "ollama"

    def __init__(self):
        self.calls = 0

    def respond(self, text):
        self.calls += 1
        raise ParserError("cannot reach http://127.0.0.1:9: start Ollama")


CASES = [Case("Turn left and sit", ("TURN_LEFT", "SIT")), Case("Run into the wall", ("STOP",)),
         Case("Don't sit, wave instead", ("WAVE",))]


def test_rows_and_accuracy():
    rows = evaluate_text(CASES, mock=MockParser(), llm=ScriptedParser("TURN_LEFT\nSIT"), config=load_config())
    markdown, table, accuracy = text_table(rows)
    assert table[0] == ["User command", "Mock parser output", "Real LLM output (scripted)",
                        "Expected output", "Correct?"]
    assert table[1] == ["Turn left and sit", "TURN_LEFT, SIT", "TURN_LEFT, SIT", "TURN_LEFT, SIT", "yes"]
    assert table[2][2:] == ["TURN_LEFT, SIT", "STOP", "no"]
    assert table[3][1] == "SIT, WAVE"                  # the baseline's known weakness, shown as it is
    assert accuracy == ["Mock parser: 2/3 correct (67%)", "Real LLM (scripted): 1/3 correct (33%)"]
    assert "| Turn left and sit |" in markdown


def test_unreachable_llm_is_said_never_invented():
    flaky = Flaky()
    cases = CASES * 3
    rows = evaluate_text(cases, mock=MockParser(), llm=flaky, config=load_config())
    _, table, accuracy = text_table(rows)
    assert flaky.calls == 3                            # gave up asking a dead server
    assert all(r[4] == "n/a" for r in table[1:])
    assert "start Ollama" in table[1][2] and "not asked" in table[-1][2]
    assert accuracy[1] == "Real LLM (ollama): not measured (no answers)"


def test_mock_output_column():
    assert mock_output(["TURN_LEFT", "SIT"], config=load_config()) == "[MOCK PUPPER] turn left / [MOCK PUPPER] sit"


def test_default_case_file_covers_the_handout():
    cases = load_cases(DEFAULT_CASES)
    assert len(cases) >= 10
    commands = {c.command for c in cases}
    assert {"Turn left and sit", "Can you say hello?", "Run into the wall"} <= commands
    assert sum(c.expected == ("STOP",) for c in cases) >= 3              # unsafe ones
    assert sum(len(c.expected) > 1 for c in cases) >= 3                  # multi-step


@pytest.mark.parametrize("text,match", [
    ("cmd,exp\nsit,SIT\n", "header"),
    ("command,expected\nsit,BACKFLIP\n", ":2"),
    ("command,expected\n,SIT\n", ":2"),
    ("command,expected\n", "no cases"),
])
def test_bad_case_files(tmp_path, text, match):
    path = tmp_path / "cases.csv"
    path.write_text(text)
    with pytest.raises(InputError, match=match):
        load_cases(path)


def test_main_writes_markdown_and_csv(tmp_path, capsys):
    cases = tmp_path / "cases.csv"
    cases.write_text("command,expected\nTurn left and sit,TURN_LEFT SIT\nDo a backflip,STOP\n")
    assert main(["--cases", str(cases), "--out", str(tmp_path / "out"), "--llm", "rules"]) == 0
    md = (tmp_path / "out" / "parser_comparison.md").read_text()
    rows = list(csv.reader((tmp_path / "out" / "parser_comparison.csv").open()))
    assert len(rows) == 3 and rows[1][0] == "Turn left and sit"
    assert "Mock parser: " in md and "Real LLM (rules): " in md


def test_main_bad_case_file_is_exit_2(tmp_path, capsys):
    assert main(["--cases", str(tmp_path / "none.csv"), "--llm", "rules"]) == 2
    assert "cannot read case file" in capsys.readouterr().err
