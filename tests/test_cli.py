"""The CLI as a user runs it: subprocesses, stdin closed, exit codes, one JSON object with --json."""

from __future__ import annotations

import json
import signal
import subprocess
import sys

import pytest

from pupper_bt.history import read_history
from tests.conftest import ROOT, run_cli, subprocess_env

MOTION = ("move forward", "move backward", "turn left", "turn right")


def as_json(result) -> dict:
    lines = [line for line in result.stdout.splitlines() if line.strip()]
    assert len(lines) == 1, result.stdout           # exactly one JSON object, nothing else
    return json.loads(lines[0])


@pytest.fixture
def history(tmp_path):
    return tmp_path / "history.jsonl"


def cli(*args, history=None, **kw):
    extra = ("--history", str(history)) if history else ("--no-history",)
    return run_cli(*args, *extra, **kw)


def test_main_job_turn_left_and_sit():
    result = cli("--text", "turn left and sit", "--parser", "rules")
    assert result.returncode == 0, result.stderr
    lines = [l for l in result.stdout.splitlines() if l.startswith("[MOCK PUPPER]")]
    assert lines == ["[MOCK PUPPER] turn left", "[MOCK PUPPER] sit"]
    out = result.stdout
    assert out.index("input:") < out.index("raw:") < out.index("commands:") < out.index("tree:") \
        < out.index("[MOCK PUPPER] turn left")


def test_default_parser_is_offline_and_says_so():
    result = cli("--text", "turn left and sit")           # OLLAMA_URL points at a closed port
    assert result.returncode == 0
    assert "rules" in result.stderr and "--parser" in result.stderr


def test_json_contract():
    data = as_json(cli("--text", "turn left and sit", "--parser", "rules", "--json"))
    for key in ("text", "transcript", "parser", "raw", "commands", "rejected", "status", "events"):
        assert key in data
    assert data["commands"] == ["TURN_LEFT", "SIT"]
    assert data["status"] == "SUCCESS" and data["transcript"] is None
    assert data["events"] == ["turn left", "sit"]
    assert data["parser"] == "rules" and data["text"] == "turn left and sit"


def test_unsafe_request_is_stop_and_no_motion():
    result = cli("--text", "Run into the wall.", "--parser", "rules", "--json")
    data = as_json(result)
    assert data["commands"] == ["STOP"]
    assert not set(data["events"]) & set(MOTION)
    assert "[MOCK PUPPER] move" not in result.stderr


@pytest.mark.parametrize("args,code,needle", [
    (("--text", ""), 1, "empty"),
    (("--text", "a" * 100_000), 2, "characters long"),
    (("--config", "/nonexistent.json", "--text", "sit"), 2, "not found"),
    (("--tree", "/nonexistent.json"), 2, "not found"),
    (("--render", "/tmp/x.jpg", "--dry-run", "--text", "sit"), 2, ".dot, .svg or .png"),
])
def test_bad_input_is_one_line_and_never_a_traceback(args, code, needle):
    result = cli(*args, "--parser", "rules")
    assert result.returncode == code
    assert "Traceback" not in result.stderr
    text = result.stderr + result.stdout
    assert needle in text
    assert not any(f"[MOCK PUPPER] {m}" in text for m in MOTION)
    if code == 2:
        errors = [l for l in result.stderr.splitlines() if l.startswith("error:")]
        assert len(errors) == 1


def test_binary_stdin_is_refused():
    proc = subprocess.run([sys.executable, "-m", "pupper_bt.run", "--text", "-", "--no-history"],
                          input=bytes(range(256)) * 40, capture_output=True, cwd=ROOT,
                          env=subprocess_env(), timeout=60)
    assert proc.returncode == 2
    assert b"Traceback" not in proc.stderr
    assert b"binary" in proc.stderr or b"UTF-8" in proc.stderr


def test_stdin_text():
    result = cli("--text", "-", "--parser", "rules", "--json", stdin="wave\n")
    assert as_json(result)["commands"] == ["WAVE"]


def test_usage_error_exits_2():
    assert cli("--parser", "rules").returncode == 2                    # no input given
    assert cli("--text", "sit", "--backend", "moon").returncode == 2


def test_dry_run_executes_nothing_and_renders(tmp_path):
    target = tmp_path / "plan.svg"
    result = cli("--text", "stand up and wave", "--parser", "rules", "--dry-run", "--render",
                 str(target), "--json")
    data = as_json(result)
    assert result.returncode == 0 and data["status"] == "DRY_RUN"
    assert data["events"] == [] and "[MOCK PUPPER]" not in result.stderr
    assert (tmp_path / "plan.dot").read_text().startswith("digraph")
    assert target.read_text().lstrip().startswith("<?xml")


def test_dot_render_is_accepted_by_graphviz(tmp_path):
    target = tmp_path / "out.dot"
    assert cli("--text", "turn left and sit", "--parser", "rules", "--render", str(target)).returncode == 0
    check = subprocess.run(["dot", "-Tsvg", str(target)], capture_output=True, text=True)
    assert check.returncode == 0 and "TURN_LEFT" in check.stdout


def test_tree_file_runs():
    result = cli("--tree", "trees/greeting.json", "--json")
    data = as_json(result)
    assert data["status"] == "SUCCESS" and data["parser"] == "tree"
    assert data["events"] == ["stand", "wave", "wave", "sit"]


def test_refused_plan_exits_1_and_only_stops(tmp_path):
    from pupper_bt.commands import DEFAULT_CONFIG_PATH

    config = json.loads(DEFAULT_CONFIG_PATH.read_text())
    config["max_commands"] = 1
    path = tmp_path / "commands_config.json"
    path.write_text(json.dumps(config))
    result = cli("--text", "stand up and wave", "--parser", "rules", "--config", str(path), "--json")
    data = as_json(result)
    assert result.returncode == 1
    assert data["status"] == "REFUSED" and data["commands"] == ["STOP"]
    assert "max_commands=1" in data["reason"]
    assert data["events"] == ["stop"]


def test_every_utterance_is_recorded(history):
    cli("--text", "turn left and sit", "--parser", "rules", history=history)
    cli("--text", "a" * 5000, "--parser", "rules", history=history)
    cli("--text", "", "--parser", "rules", history=history)
    lines = [json.loads(l) for l in history.read_text().splitlines()]
    assert lines[0]["status"] == "STARTED" and lines[1]["id"] == lines[0]["id"]  # write-ahead
    records = read_history(history)
    assert [r["status"] for r in records] == ["SUCCESS", "REFUSED", "REFUSED"]
    assert records[0]["commands"] == ["TURN_LEFT", "SIT"] and records[0]["events"] == ["turn left", "sit"]
    assert records[1]["error"].startswith("input is 5000 characters long")
    assert records[1]["text"] == "a" * 200                        # kept, bounded
    assert all("time" in r for r in records)


def test_sim_time_by_default_realtime_on_request():
    fast = as_json(cli("--text", "move forward", "--parser", "rules", "--json"))
    assert fast["outcomes"][0]["elapsed_s"] == pytest.approx(1.0, abs=0.06)


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "Ctrl+C"])
def test_signal_mid_motion_stops_the_robot(signum):
    proc = subprocess.Popen(
        [sys.executable, "-m", "pupper_bt.run", "--text", "move forward", "--parser", "rules",
         "--realtime", "--no-history"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True,
        cwd=ROOT, env=subprocess_env())
    # Wait for the motion to have started (an event, not a sleep), then terminate.
    for line in proc.stdout:
        if line.startswith("[MOCK PUPPER] move forward"):
            break
    proc.send_signal(signum)
    rest, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err[-2000:]
    assert "[MOCK PUPPER] stop" in rest
    assert "interrupted" in err and "Traceback" not in err
