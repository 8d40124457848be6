"""SUCCESS means observed: a command the robot (or simulator) could not have done is FAILURE with
its reason, never SUCCESS when its time is up. (Pupper v3: test_pupper_v3_backend.py; the ROS 2
simulator across processes: test_ros2_integration.py.)"""

from __future__ import annotations

import json

from pupper_bt.backends import make_backend
from pupper_bt.clock import FakeClock
from pupper_bt.commands import DEFAULT_CONFIG_PATH, load_config
from pupper_bt.karel import KarelPupper


def test_the_in_process_simulator_fails_a_high_level_command_it_does_not_know(tmp_path):
    data = json.loads(DEFAULT_CONFIG_PATH.read_text())
    data["commands"]["LIE_DOWN"] = {"kind": "high_level", "duration_s": 1.0, "timeout_s": 3.0}
    path = tmp_path / "commands_config.json"
    path.write_text(json.dumps(data))
    config, clock = load_config(path), FakeClock()
    robot = KarelPupper(backend=make_backend("sim", clock=clock, config=config, echo=None),
                        clock=clock, config=config)
    report = robot.run(["STAND", "LIE_DOWN", "SIT"])
    assert report.status == "FAILURE"
    assert report.failed.command == "LIE_DOWN" and "the simulator has no LIE_DOWN" in report.reason
    assert [o.status for o in report.outcomes] == ["SUCCESS", "FAILURE", "NOT_RUN"]
    assert robot.run(["STAND", "SIT"]).ok  # a known one afterwards is not affected
