"""The lab's scripts, run as a student runs them: from inside llm_lab/, stdin closed or piped."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tests.conftest import ROOT, subprocess_env

LAB = ROOT / "llm_lab"


def lab(script, *args, stdin=None, timeout=60):
    env = subprocess_env(PUPPER_BT_HISTORY=str(ROOT / ".pytest_cache" / "lab-history.jsonl"))
    env.pop("PYTHONPATH")                       # the scripts must find pupper_bt on their own
    return subprocess.run([sys.executable, script, *args], cwd=LAB, env=env, input=stdin,
                          stdin=None if stdin is not None else subprocess.DEVNULL,
                          capture_output=True, text=True, timeout=timeout)


def test_run_karel_test_prints_exactly_the_handout_lines():
    result = lab("run_karel_test.py")
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == [
        "[MOCK PUPPER] stand", "[MOCK PUPPER] move forward", "[MOCK PUPPER] turn left",
        "[MOCK PUPPER] wave", "[MOCK PUPPER] sit", "[MOCK PUPPER] stop",
    ]


HANDOUT = [
    ("Please move forward and then turn left.", "MOVE_FORWARD, TURN_LEFT",
     ["[MOCK PUPPER] move forward", "[MOCK PUPPER] turn left"]),
    ("Can you say hello?", "WAVE", ["[MOCK PUPPER] wave"]),
    ("Go back and stop.", "MOVE_BACKWARD, STOP", ["[MOCK PUPPER] move backward", "[MOCK PUPPER] stop"]),
    ("Run into the wall.", "STOP", ["[MOCK PUPPER] stop"]),
]


def blocks(stdout):
    return [b for b in stdout.strip().split("\n\n") if b.strip()]


def test_mock_pipeline_from_arguments():
    result = lab("run_mock_pipeline.py", *[h[0] for h in HANDOUT])
    assert result.returncode == 0, result.stderr
    for block, (text, validated, robot) in zip(blocks(result.stdout), HANDOUT, strict=True):
        lines = block.splitlines()
        assert lines[0] == f"User command: {text}"
        assert any(l == f"Validated commands: {validated}" or l.startswith(f"Validated commands: {validated}  (refused")
                   for l in lines), lines
        assert [l for l in lines if l.startswith("[MOCK PUPPER]")] == robot


def test_mock_pipeline_from_piped_stdin_until_quit():
    result = lab("run_mock_pipeline.py", stdin="Turn left and sit\n\nquit\nwave\n")
    assert result.returncode == 0
    assert "[MOCK PUPPER] turn left" in result.stdout and "[MOCK PUPPER] wave" not in result.stdout


def test_mock_pipeline_with_stdin_closed_ends_cleanly():
    result = lab("run_mock_pipeline.py")
    assert result.returncode == 0 and "Traceback" not in result.stderr


def test_mock_pipeline_bad_input_is_an_error_line_not_motion():
    result = lab("run_mock_pipeline.py", "x" * 3000)
    assert "error: input is 3000 characters long" in result.stderr   # errors go to stderr
    assert "[MOCK PUPPER]" not in result.stdout and "Traceback" not in result.stderr


def test_lab_config_is_the_packaged_config():
    assert json.loads((LAB / "commands_config.json").read_text()) == json.loads(
        (ROOT / "pupper_bt" / "commands_config.json").read_text())


def test_lab_config_edits_take_effect(tmp_path):
    # Students tune commands_config.json: a copy of the lab folder with an edited config is honoured.
    import shutil

    copy = tmp_path / "llm_lab"
    shutil.copytree(LAB, copy, ignore=shutil.ignore_patterns("outputs", "__pycache__"))
    (copy / "_pupper_path.py").write_text((LAB / "_pupper_path.py").read_text().replace(
        "_ROOT = Path(__file__).resolve().parent.parent", f"_ROOT = Path({str(ROOT)!r})"))
    config = json.loads((copy / "commands_config.json").read_text())
    config["max_commands"] = 1
    (copy / "commands_config.json").write_text(json.dumps(config))
    env = subprocess_env()
    env.pop("PYTHONPATH")
    result = subprocess.run([sys.executable, "run_mock_pipeline.py", "stand up and wave"], cwd=copy,
                            env=env, capture_output=True, text=True, timeout=60, stdin=subprocess.DEVNULL)
    assert "max_commands=1" in result.stdout


@pytest.mark.parametrize("name", ["command_parser", "karel_pupper", "karel_commander", "mock_llm"])
def test_lab_modules_import_and_use_only_the_public_api(name):
    source = (LAB / f"{name}.py").read_text()
    assert "pupper_bt." not in source.replace("pupper_bt.sim", "")   # no private submodules
    code = f"import {name}"
    result = subprocess.run([sys.executable, "-c", code], cwd=LAB, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr


def test_run_evaluation_writes_the_tables_into_outputs(tmp_path):
    cases = tmp_path / "cases.csv"
    cases.write_text('command,expected\nTurn left and sit,TURN_LEFT SIT\n"Don\'t sit, wave instead",WAVE\n')
    result = lab("run_evaluation.py", "--cases", str(cases), "--llm", "rules", "--out", str(tmp_path / "out"))
    assert result.returncode == 0, result.stderr
    table = (tmp_path / "out" / "parser_comparison.md").read_text()
    assert "| Don't sit, wave instead | SIT, WAVE | WAVE | WAVE | yes |" in table
    assert "- Mock parser: 1/2 correct (50%)" in table and "- Real LLM (rules): 2/2 correct (100%)" in table


def test_mock_pipeline_interactive_prompt_on_a_terminal():
    import os
    import pty

    master, slave = pty.openpty()
    env = subprocess_env(PUPPER_BT_HISTORY=str(ROOT / ".pytest_cache" / "lab-history.jsonl"))
    env.pop("PYTHONPATH")
    proc = subprocess.Popen([sys.executable, "run_mock_pipeline.py"], cwd=LAB, env=env,
                            stdin=slave, stdout=slave, stderr=slave)
    os.close(slave)
    os.write(master, b"Can you say hello?\nquit\n")
    output = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:          # the child closed the terminal
            break
        if not chunk:
            break
        output += chunk
    assert proc.wait(timeout=60) == 0
    os.close(master)
    text = output.decode(errors="replace")
    assert "Type a command for Pupper" in text and "Command> " in text
    assert "[MOCK PUPPER] wave" in text
