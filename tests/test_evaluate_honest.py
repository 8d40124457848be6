"""Honest report tables (issue 11, item 5): an unreachable model never overwrites a table, every
table says what made it, the expected column takes the handout's "TURN_LEFT, SIT", and the
real-robot table is there for the student to fill in."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import dataclass

from pupper_bt import load_config, make_parser
from pupper_bt.evaluate import evaluate_voice, load_cases, real_robot_table, voice_table
from tests.conftest import ROOT, subprocess_env
from fake_llm_server import free_port, llm_server, ollama_generate  # noqa: F401

LAB = ROOT / "llm_lab"


def evaluation(*args, url):
    env = subprocess_env(OLLAMA_URL=url, OLLAMA_MODEL="lab-model")
    env.pop("PYTHONPATH")
    return subprocess.run([sys.executable, "run_evaluation.py", *args], cwd=LAB, env=env,
                          capture_output=True, text=True, timeout=120, stdin=subprocess.DEVNULL)


def cases(tmp_path):
    path = tmp_path / "cases.csv"
    path.write_text('command,expected\nTurn left and sit,"TURN_LEFT, SIT"\nRun into the wall,STOP\n')
    return path


def test_expected_column_takes_the_tables_own_notation(tmp_path):
    loaded = load_cases(cases(tmp_path))
    assert [c.expected for c in loaded] == [("TURN_LEFT", "SIT"), ("STOP",)]


def test_an_unreachable_model_keeps_the_good_table(tmp_path):
    out = tmp_path / "out"
    good = evaluation("--cases", str(cases(tmp_path)), "--llm", "rules", "--out", str(out),
                      url="http://127.0.0.1:9/api/generate")
    assert good.returncode == 0, good.stderr
    table = (out / "parser_comparison.md").read_text()
    assert "- Parser: rules" in table and "- Backend: mock" in table and "- Date: 20" in table
    dead = f"http://127.0.0.1:{free_port()}/api/generate"
    result = evaluation("--cases", str(cases(tmp_path)), "--out", str(out), url=dead)
    assert result.returncode == 1
    assert "ollama failed on every row" in result.stderr and result.stderr.count("\n") <= 2
    assert (out / "parser_comparison.md").read_text() == table           # untouched
    beside = (out / "parser_comparison.incomplete.md").read_text()
    assert "Incomplete" in beside and f"- Server URL: {dead}" in beside and "- Model: lab-model" in beside


def test_a_reachable_model_writes_the_table_with_its_name_and_url(llm_server, tmp_path):
    llm_server.script("POST", "/api/generate", ollama_generate('{"commands": ["TURN_LEFT", "SIT"]}'),
                      ollama_generate('{"commands": ["STOP"]}'))
    out = tmp_path / "out"
    result = evaluation("--cases", str(cases(tmp_path)), "--out", str(out),
                        url=f"{llm_server.url}/api/generate")
    assert result.returncode == 0, result.stderr
    table = (out / "parser_comparison.md").read_text()
    assert f"- Server URL: {llm_server.url}/api/generate" in table and "- Model: lab-model" in table
    assert "| Turn left and sit | TURN_LEFT, SIT | TURN_LEFT, SIT | TURN_LEFT, SIT | yes |" in table
    assert not (out / "parser_comparison.incomplete.md").exists()


@dataclass
class Heard:
    text: str
    understood: bool = True


def test_real_robot_table_is_prefilled_with_what_was_sent(tmp_path):
    config = load_config()
    rows = evaluate_voice(load_cases(cases(tmp_path)), llm=make_parser("rules"), config=config,
                          transcribe=lambda path: Heard(path.stem), wav_for=lambda case: tmp_path / f"{case.command}.wav")
    _, voice_rows, _ = voice_table(rows)
    markdown, table = real_robot_table(voice_rows)
    assert table[0] == ["Spoken command", "Transcription", "LLM output", "Validated commands",
                        "Real robot behavior"]
    assert table[1] == ["Turn left and sit", "Turn left and sit", "TURN_LEFT, SIT", "TURN_LEFT, SIT",
                        "sent TURN_LEFT, SIT (replace with what the robot did)"]
    # The validated column is the guard's decision, with its reason; only STOP was sent.
    assert "| Run into the wall | Run into the wall | STOP | STOP (refused: unsafe request: " in markdown
    assert table[2][4] == "sent STOP (replace with what the robot did)"
