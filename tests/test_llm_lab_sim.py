"""The lab's simulator scripts against the real ROS 2 simulator node (real rclpy, separate processes)."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from tests.conftest import ROOT
from tests.test_ros2_integration import ros  # noqa: F401  (the fixture: a simulator per test)

LAB = ROOT / "llm_lab"


def lab(ros, script, *args, **env):
    return subprocess.run([sys.executable, script, *args], cwd=LAB, env={**ros.env, **env},
                          stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=120)


def test_text_pipeline_drives_the_simulator(ros):
    _, probe = ros.up()
    result = lab(ros, "run_sim_llm_pipeline.py", "--parser", "rules",
                 "Stand up.", "Move forward.", "Turn left.", "Run into the wall.")
    assert result.returncode == 0, result.stderr
    assert "Validated commands: STOP  (refused: unsafe request" in result.stdout
    state = probe.wait_state(lambda s: s["high_level_received"] == ["STAND", "STOP"], timeout_s=30)["state"]
    # The bridge ends motions on a 10 ms timer; the margin is for a loaded 2-core CI machine.
    assert state["x_m"] == pytest.approx(0.20, abs=0.03)
    assert state["theta_rad"] == pytest.approx(0.80, abs=0.1)
    assert state["state"] == "STOP"


def test_unreachable_llm_is_one_error_line_and_stop(ros):
    _, probe = ros.up()
    result = lab(ros, "run_sim_llm_pipeline.py", "Move forward.",
                 OLLAMA_URL="http://127.0.0.1:9/api/generate")
    assert result.returncode == 1
    errors = [l for l in result.stderr.splitlines() if l.startswith("error:")]   # on stderr
    assert len(errors) == 1 and "127.0.0.1:9" in errors[0] and "--parser rules" in errors[0]
    state = probe.wait_state(lambda s: s["high_level_received"] == ["STOP"], timeout_s=30)["state"]
    assert state["nonzero_twists_received"] == 0 and state["x_m"] == 0.0


def test_evaluate_adds_the_simulator_column(ros, tmp_path):
    ros.up()
    cases = tmp_path / "cases.csv"
    cases.write_text("command,expected\nMove forward.,MOVE_FORWARD\nSit down.,SIT\nRun into the wall,STOP\n")
    result = subprocess.run(
        [sys.executable, "-m", "pupper_bt.evaluate", "--cases", str(cases), "--llm", "rules",
         "--backend", "ros2", "--out", str(tmp_path / "out")],
        cwd=ROOT, env=ros.env, capture_output=True, text=True, timeout=120, stdin=subprocess.DEVNULL)
    assert result.returncode == 0, result.stderr
    table = (tmp_path / "out" / "simulator_pipeline.md").read_text()
    rows = {line.split(" | ")[0].lstrip("| "): line for line in table.splitlines()[3:]}
    moved = re.search(r"pose x ([+-][\d.]+) m", rows["Move forward."])
    assert moved and float(moved[1]) == pytest.approx(0.20, abs=0.03), rows["Move forward."]
    assert "state STAND -> SIT" in rows["Sit down."]
    assert "no motion received" in rows["Run into the wall"] and "received STOP" in rows["Run into the wall"]


def test_bridge_script_sends_validated_commands_only(ros):
    _, probe = ros.up()
    result = lab(ros, "ros2_pupper_bridge.py", "MOVE_FORWARD", "sit")
    assert result.returncode == 0, result.stderr
    assert "Sent: move forward, sit (SUCCESS)" in result.stdout
    state = probe.wait_state(lambda s: s["high_level_received"] == ["SIT"], timeout_s=30)["state"]
    assert state["x_m"] == pytest.approx(0.20, abs=0.03)
    refused = lab(ros, "ros2_pupper_bridge.py", "MOVE_FORWARD", "os.system('ls')")
    assert refused.returncode == 1 and "refused: not an allowed command" in refused.stdout
    assert probe.wait_state(lambda s: s["high_level_received"] == ["SIT", "STOP"], timeout_s=30)["state"]["x_m"] \
        == pytest.approx(state["x_m"], abs=0.005)


def test_bridge_script_without_simulator_is_a_clear_error():
    from tests.test_ros2_integration import ros_env

    env = {**ros_env()}
    result = subprocess.run([sys.executable, "ros2_pupper_bridge.py", "SIT"], cwd=LAB, env=env,
                            stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert "no simulator or robot is listening on /cmd_vel" in result.stderr
    assert "Traceback" not in result.stderr
