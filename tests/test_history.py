"""The write-ahead utterance log: STARTED before the robot moves, the outcome under the same id,
no motion without a record, and nothing that can be said (or typed into argv) crashes it."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

import pytest

from pupper_bt import KarelPupper, MockBackend
from pupper_bt.errors import HistoryError
from pupper_bt.history import append_record, check_history, read_history
from pupper_bt.pipeline import Pipeline
from tests.conftest import ROOT, run_cli, subprocess_env
from tests.fakes import ScriptedParser


@pytest.fixture
def robot(clock, lines):
    return KarelPupper(backend=MockBackend(clock=clock, echo=lines.append), clock=clock)


def raw_lines(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_started_is_written_before_the_robot_moves(clock, lines, tmp_path):
    log = tmp_path / "h.jsonl"
    seen_at_start = []

    class Witness(MockBackend):
        def start(self, command, spec=None):
            seen_at_start.append(raw_lines(log))  # what the log held when the robot was told
            super().start(command, spec)

    robot = KarelPupper(backend=Witness(clock=clock, echo=lines.append), clock=clock)
    turn = Pipeline(parser=ScriptedParser("TURN_LEFT\nSIT"), robot=robot, history=log).say("turn left and sit")
    first = seen_at_start[0]
    assert [r["status"] for r in first] == ["STARTED"]
    assert first[0]["commands"] == ["TURN_LEFT", "SIT"] and first[0]["events"] == []
    started, outcome = raw_lines(log)
    assert started["id"] == outcome["id"] == turn.record()["id"] and len(started["id"]) == 32
    assert outcome["status"] == "SUCCESS"
    assert set(started) == set(outcome)  # every key the outcome has, the STARTED record has too


def test_ids_are_unique_per_utterance(robot, tmp_path):
    log = tmp_path / "h.jsonl"
    pipeline = Pipeline(parser=ScriptedParser("SIT"), robot=robot, history=log)
    pipeline.say("sit")
    pipeline.say("sit")
    ids = [r["id"] for r in raw_lines(log)]
    assert ids[0] == ids[1] != ids[2] == ids[3]
    assert [r["status"] for r in read_history(log)] == ["SUCCESS", "SUCCESS"]


@pytest.mark.parametrize("kind", ["directory", "fifo", "device", "under_a_file"])
def test_an_unwritable_log_means_the_robot_does_not_move(robot, lines, tmp_path, kind):
    if kind == "directory":
        target = tmp_path
    elif kind == "fifo":
        target = tmp_path / "fifo"
        os.mkfifo(target)
    elif kind == "device":
        target = "/dev/full"
    else:
        (tmp_path / "file").write_text("x")
        target = tmp_path / "file" / "h.jsonl"
    pipeline = Pipeline(parser=ScriptedParser("MOVE_FORWARD"), robot=robot, history=target)
    with pytest.raises(HistoryError) as info:
        pipeline.say("go")
    assert lines == [] and robot.backend.events == ()
    message = str(info.value)
    assert "\n" not in message and "PUPPER_BT_HISTORY" in message
    assert "--no-history" not in message      # a library caller has no flags (the CLI's: test_cli)
    assert pipeline.last_turn.status == "REFUSED" and pipeline.last_turn.error == message


def test_history_false_never_touches_a_log(robot, lines):
    Pipeline(parser=ScriptedParser("SIT"), robot=robot, history=False).say("sit")
    assert lines == ["[MOCK PUPPER] sit"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write a read-only file")
def test_a_read_only_file_is_refused(tmp_path):
    target = tmp_path / "h.jsonl"
    target.write_text("")
    target.chmod(0o444)
    with pytest.raises(HistoryError, match="Permission denied"):
        check_history(target)


def test_a_file_without_final_newline_gets_one_before_the_append(tmp_path):
    target = tmp_path / "h.jsonl"
    target.write_bytes(b'{"old": 1}')  # an editor, or a writer killed mid-line
    append_record({"new": 2}, target)
    first, second = target.read_text().splitlines()
    assert json.loads(first) == {"old": 1} and json.loads(second)["new"] == 2
    assert target.read_bytes().endswith(b"\n")


def test_lone_surrogates_are_written_as_json_escapes(tmp_path):
    target = tmp_path / "h.jsonl"
    assert append_record({"text": "go \udcff\udcfe"}, target) == target
    data = target.read_bytes()
    data.decode("utf-8")  # still valid UTF-8
    assert json.loads(data)["text"] == "go \udcff\udcfe"


def test_cli_with_an_unusable_log_exits_2_with_one_line_and_moves_nothing(tmp_path):
    for target in ("/dev/full", str(tmp_path)):
        result = run_cli("--text", "move forward", "--parser", "rules", "--history", target)
        assert result.returncode == 2
        assert "[MOCK PUPPER]" not in result.stdout
        assert result.stderr.count("\n") == 1 and result.stderr.startswith("error: utterance log")
    result = run_cli("--text", "move forward", "--parser", "rules", "--no-history",
                     env=subprocess_env(PUPPER_BT_HISTORY="/dev/full"))
    assert result.returncode == 0 and "[MOCK PUPPER] move forward" in result.stdout


def test_cli_undecodable_argv_is_logged_not_a_traceback(tmp_path):
    log = tmp_path / "h.jsonl"
    result = subprocess.run(
        [sys.executable.encode(), b"-m", b"pupper_bt.run", b"--text", b"sit \xff\xfe down",
         b"--parser", b"rules", b"--history", str(log).encode(), b"--json"],
        capture_output=True, cwd=ROOT, env=subprocess_env(), stdin=subprocess.DEVNULL, timeout=60)
    assert b"Traceback" not in result.stderr, result.stderr
    assert result.returncode in (0, 1, 2)
    printed = json.loads(result.stdout)
    [record] = read_history(log)
    assert record["id"] == printed["id"] and record["status"] == printed["status"]


def test_sigkill_mid_plan_leaves_the_started_record(tmp_path):
    log = tmp_path / "h.jsonl"
    proc = subprocess.Popen(
        [sys.executable, "-m", "pupper_bt.run", "--text", "move forward then turn left then sit",
         "--parser", "rules", "--realtime", "--history", str(log)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True,
        cwd=ROOT, env=subprocess_env())
    for line in proc.stdout:
        if line.startswith("[MOCK PUPPER] move forward"):
            break
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    [started] = raw_lines(log)
    assert started["status"] == "STARTED" and started["commands"] == ["MOVE_FORWARD", "TURN_LEFT", "SIT"]
    assert read_history(log) == [started]
