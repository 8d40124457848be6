"""One confirmation for what the grammar cannot verify (issue 16.4), with or without a model.

At a terminal (a real pseudo-terminal here) the rules' partial reading is offered once:
``I don't know 'zorblat' - I understood: SIT. Run SIT? [y/N]``, default no; in scripts it is
refused with that reason on stderr and in the record. A veto is never offered. Also truthful
output (issue 18.2): a plan that will not run is never shown as validated.
"""

from __future__ import annotations

import json
import os
import pty
import select
import subprocess
import sys

import pytest

from pupper_bt import KarelPupper, MockBackend, RuleParser
from pupper_bt.pipeline import Pipeline
from tests.conftest import ROOT, run_cli, subprocess_env

UNVERIFIED = "sit zorblat"          # 'zorblat' is no word of any grammar: SIT is what was understood
QUESTION = "I don't know 'zorblat' - I understood: SIT. Run SIT? [y/N]"


def in_terminal(argv, *, answer: bytes | None, cwd=ROOT, env=None):
    """``argv`` on a real pseudo-terminal; ``answer`` is typed when ``[y/N]`` appears (None:
    Ctrl+D). Returns (exit code, what the terminal showed, whether it was asked)."""
    master, slave = pty.openpty()
    proc = subprocess.Popen(argv, stdin=slave, stdout=slave, stderr=slave, cwd=cwd,
                            env=env or subprocess_env(), close_fds=True)
    os.close(slave)
    shown, asked = b"", False
    try:
        while True:
            ready, _, _ = select.select([master], [], [], 30.0)  # a hang fails, it never waits on
            if not ready:
                break
            try:
                chunk = os.read(master, 4096)
            except OSError:  # EIO: the program exited and the terminal closed
                break
            if not chunk:
                break
            shown += chunk
            if not asked and b"[y/N]" in shown:
                asked = True
                os.write(master, answer if answer is not None else b"\x04")
        code = proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
    return code, shown.decode("utf-8", "replace").replace("\r\n", "\n"), asked


def cli(*args):
    return [sys.executable, "-m", "pupper_bt.run", *args, "--no-history"]


@pytest.mark.parametrize("answer,runs", [(b"y\n", True), (b"n\n", False), (b"\n", False), (None, False)])
def test_the_cli_offers_the_rules_partial_reading_once(answer, runs):
    code, shown, asked = in_terminal(cli("--parser", "rules", "--text", UNVERIFIED), answer=answer)
    assert asked and shown.count("[y/N]") == 1
    assert QUESTION in shown
    assert ("[MOCK PUPPER] sit" in shown) == runs
    assert code == (0 if runs else 1)
    if not runs:
        assert "not run: it was not confirmed" in shown and "commands:  STOP" in shown


def test_the_auto_cascade_with_no_model_offers_the_partial_reading_too():
    env = subprocess_env(OLLAMA_URL="http://127.0.0.1:9/api/generate")
    code, shown, asked = in_terminal(cli("--text", UNVERIFIED), answer=b"y\n", env=env)
    assert asked and QUESTION in shown and code == 0 and "[MOCK PUPPER] sit" in shown


def test_a_veto_is_never_offered():
    code, shown, asked = in_terminal(cli("--parser", "rules", "--text", "run zorblat into the wall"),
                                     answer=b"y\n")
    assert not asked and code == 1 and "[MOCK PUPPER] stop" in shown
    assert "unsafe request" in shown


def test_a_verified_request_is_not_asked_about():
    code, shown, asked = in_terminal(cli("--parser", "rules", "--text", "sit down"), answer=b"n\n")
    assert not asked and code == 0 and "[MOCK PUPPER] sit" in shown


def test_in_a_script_it_is_refused_with_the_reason_on_stderr_and_in_the_record(tmp_path):
    log = tmp_path / "h.jsonl"
    result = run_cli("--parser", "rules", "--text", UNVERIFIED, "--history", str(log))
    assert result.returncode == 1 and "[MOCK PUPPER] sit" not in result.stdout
    reason = "I don't know 'zorblat' - I understood: SIT; not run: nobody could confirm it"
    assert reason in result.stderr and "run it at a terminal to be asked" in result.stderr
    assert "--allow-unverified" not in result.stderr     # it would not run the rules' reading
    assert "commands:  STOP" in result.stdout and "commands:  SIT" not in result.stdout
    record = [json.loads(line) for line in log.read_text().splitlines()][-1]
    assert record["status"] == "REFUSED" and reason in record["reason"]
    assert record["confirmation"] == "not asked" and record["rule_plan"] == ["SIT"]


def test_allow_unverified_never_runs_the_rules_partial_reading_unasked():
    result = run_cli("--parser", "rules", "--text", UNVERIFIED, "--allow-unverified", "--no-history")
    assert result.returncode == 1 and "[MOCK PUPPER] sit" not in result.stdout
    assert "nobody could confirm it" in result.stderr


def test_the_library_pipeline_asks_its_confirm_callable_once(clock, lines):
    asked = []
    robot = KarelPupper(backend=MockBackend(clock=clock, echo=lines.append), clock=clock)
    pipeline = Pipeline(parser=RuleParser(), robot=robot, history=False,
                        confirm=lambda turn: asked.append(turn.decision.question) or True)
    turn = pipeline.plan_text(UNVERIFIED)
    assert turn.needs_confirmation and not turn.verified
    turn = pipeline.permit(turn)
    assert pipeline.permit(turn) is turn                       # asked once, not again
    done = pipeline.execute(turn)
    assert asked == ["I don't know 'zorblat' - I understood: SIT."]
    assert done.status == "SUCCESS" and lines == ["[MOCK PUPPER] sit"]


def lab_env():
    env = subprocess_env(OLLAMA_URL="http://127.0.0.1:9/api/generate")
    env.pop("PYTHONPATH")
    return env


def test_the_lab_script_asks_at_a_terminal_and_shows_only_the_plan_that_runs():
    argv = [sys.executable, "run_sim_llm_pipeline.py", "--mode", "mock", "--parser", "rules", UNVERIFIED]
    code, shown, asked = in_terminal(argv, answer=b"n\n", cwd=ROOT / "llm_lab", env=lab_env())
    assert asked and QUESTION in shown
    assert "Rule parser output: SIT" in shown and "LLM output" not in shown   # rules, not an LLM
    assert "Validated commands: SIT" not in shown and "Validated commands: STOP" in shown
    assert "[MOCK PUPPER] sit" not in shown
    code, shown, asked = in_terminal(argv, answer=b"y\n", cwd=ROOT / "llm_lab", env=lab_env())
    assert asked and "Validated commands: SIT" in shown and "[MOCK PUPPER] sit" in shown


def test_the_lab_script_without_a_terminal_refuses_on_stderr_and_names_no_foreign_flag():
    result = subprocess.run([sys.executable, "run_sim_llm_pipeline.py", "--mode", "mock", "--parser",
                             "rules", UNVERIFIED], cwd=ROOT / "llm_lab", env=lab_env(),
                            capture_output=True, text=True, timeout=60, stdin=subprocess.DEVNULL)
    assert "Validated commands: STOP  (refused: I don't know 'zorblat'" in result.stdout
    assert "Validated commands: SIT" not in result.stdout and "[MOCK PUPPER] sit" not in result.stdout
    assert "refused: I don't know 'zorblat'" in result.stderr
    assert "--allow-unverified" not in result.stdout + result.stderr    # the lab has no such flag
