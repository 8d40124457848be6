"""SUCCESS means observed: a command the robot (or simulator) could not have done is FAILURE with
its reason, never SUCCESS when its time is up. (Pupper v3: test_pupper_v3_backend.py and
test_pupper_v3.py.)"""

from __future__ import annotations

import json

import pytest

from pupper_bt.backends import make_backend
from pupper_bt.clock import FakeClock
from pupper_bt.commands import DEFAULT_CONFIG_PATH, load_config
from pupper_bt.karel import KarelPupper


def test_the_in_process_simulator_fails_a_high_level_command_it_does_not_know(tmp_path):
    # The plan's config adds LIE_DOWN; the simulator's (the packaged one) does not model it. (A
    # simulator given the same config models it: tests/test_config_command.py.)
    data = json.loads(DEFAULT_CONFIG_PATH.read_text())
    data["commands"]["LIE_DOWN"] = {"kind": "high_level", "duration_s": 1.0, "timeout_s": 3.0}
    path = tmp_path / "commands_config.json"
    path.write_text(json.dumps(data))
    config, clock = load_config(path), FakeClock()
    robot = KarelPupper(backend=make_backend("sim", clock=clock, config=load_config(), echo=None),
                        clock=clock, config=config)
    report = robot.run(["STAND", "LIE_DOWN", "SIT"])
    assert report.status == "FAILURE"
    assert report.failed.command == "LIE_DOWN" and "the simulator has no LIE_DOWN" in report.reason
    assert [o.status for o in report.outcomes] == ["SUCCESS", "FAILURE", "NOT_RUN"]
    assert robot.run(["STAND", "SIT"]).ok  # a known one afterwards is not affected


def test_the_ros2_simulator_reports_an_unknown_high_level_command_as_failure(tmp_path):
    """Across processes: the ROS 2 backend reads the simulator's state report, which counts a
    name it does not know; the plan fails there instead of passing when its time is up."""
    pytest.importorskip("rclpy")
    from tests.test_ros2_integration import PYTHON, Proc, Sim, finish, ros_env

    data = json.loads(DEFAULT_CONFIG_PATH.read_text())
    data["commands"]["LIE_DOWN"] = {"kind": "high_level", "duration_s": 1.0, "timeout_s": 3.0,
                                    "phrases": ["lie down"]}
    path = tmp_path / "commands_config.json"
    path.write_text(json.dumps(data))
    env = ros_env()
    sim = Sim([PYTHON, "-m", "pupper_bt.sim", "--rate", "20"], env)
    cli = None
    try:
        sim.wait_line(lambda l: l.startswith("Pupper ROS2 simulator started."), timeout_s=60)
        cli = Proc([PYTHON, "-m", "pupper_bt.run", "--backend", "ros2", "--parser", "rules",
                    "--no-history", "--json", "--config", str(path), "--text",
                    "stand up and lie down and sit down"], env)
        code, result, _ = finish(cli, timeout_s=90)
    finally:
        for proc in (cli, sim):
            if proc is not None:
                proc.end()
    assert code == 1, result
    assert [o["status"] for o in result["outcomes"]] == ["SUCCESS", "FAILURE", "NOT_RUN"]
    assert "the simulator ignored LIE_DOWN" in result["outcomes"][1]["reason"]
