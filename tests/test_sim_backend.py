"""SimBackend: the shared kinematic model behind the Backend contract, on a fake clock."""

from __future__ import annotations

import math

import pytest

from pupper_bt import Command, Executive, FakeClock, LanguageToTree, MockParser, load_config
from pupper_bt.backends import make_backend
from pupper_bt.backends.base import ActionState
from pupper_bt.backends.sim import SimBackend


def run_text(text: str, *, rate_hz: float = 20.0, clock: FakeClock | None = None):
    clock = clock or FakeClock()
    backend = SimBackend(clock=clock)
    compiled = LanguageToTree(parser=MockParser(), backend=backend, clock=clock).compile(text)
    report = Executive(backend=backend, clock=clock, rate_hz=rate_hz).run(compiled.root)
    return backend, report


def test_make_backend_builds_it_without_touching_anything(clock):
    backend = make_backend("sim", clock=clock)
    assert isinstance(backend, SimBackend) and backend.name == "sim"
    assert backend._model is None  # constructor has no side effects


def test_move_forward_goes_speed_times_duration():
    backend, report = run_text("move forward")
    assert report.status == "SUCCESS"
    pose = backend.pose
    assert pose.x_m == pytest.approx(0.20, abs=1e-9)
    assert not pose.moving


def test_the_pose_does_not_depend_on_the_tick_rate():
    # Motions end at started + duration exactly, however late the tick that notices.
    poses = [run_text("move forward, turn left, move forward", rate_hz=r)[0].pose for r in (3, 7, 20, 100)]
    for pose in poses[1:]:
        assert pose.x_m == pytest.approx(poses[0].x_m, abs=1e-9)
        assert pose.y_m == pytest.approx(poses[0].y_m, abs=1e-9)
        assert pose.theta_rad == pytest.approx(poses[0].theta_rad, abs=1e-9)
    expected_x = 0.2 + 0.2 * math.cos(0.8)
    assert poses[0].x_m == pytest.approx(expected_x) and poses[0].theta_rad == pytest.approx(0.8)


def test_a_long_motion_survives_the_staleness_rule_because_poll_refreshes_it():
    clock = FakeClock()
    config = load_config()
    spec = config.spec(Command.MOVE_FORWARD).model_copy(update={"duration_s": 3.0})
    backend = SimBackend(clock=clock)
    backend.start(Command.MOVE_FORWARD, spec)
    while backend.poll(Command.MOVE_FORWARD).state is ActionState.RUNNING:
        clock.advance(0.1)
    assert backend.pose.x_m == pytest.approx(0.6)


def test_without_polls_the_robot_stops_after_half_a_second():
    # A tick loop that hangs is a dead publisher: the model stops the robot on its own.
    clock = FakeClock()
    backend = SimBackend(clock=clock)
    backend.start(Command.MOVE_FORWARD)
    clock.advance(10.0)
    pose = backend.pose
    assert pose.x_m == pytest.approx(0.2 * 0.5) and not pose.moving


def test_sit_changes_the_state_and_stop_latches():
    backend, _ = run_text("sit")
    assert backend.pose.state == "SIT"
    backend.stop()
    pose = backend.pose
    assert pose.state == "STOP" and pose.stopped and pose.posture.value == "SIT"


def test_unsafe_request_never_moves():
    backend, report = run_text("run into the wall")
    assert report.events == ("stop",)
    pose = backend.pose
    assert (pose.x_m, pose.y_m, pose.theta_rad) == (0.0, 0.0, 0.0) and pose.state == "STOP"


def test_preemption_mid_motion_stops_where_it_was():
    clock = FakeClock()
    backend = SimBackend(clock=clock)
    compiled = LanguageToTree(parser=MockParser(), backend=backend, clock=clock).compile("move forward")
    ticks = []

    def on_tick(root):
        ticks.append(clock.now())
        if len(ticks) == 10:  # about 0.45 s into the motion
            executive.request_stop()

    executive = Executive(backend=backend, clock=clock, rate_hz=20, on_tick=on_tick)
    report = executive.run(compiled.root)
    assert report.status == "PREEMPTED"
    pose = backend.pose
    assert pose.stopped and not pose.moving
    assert 0.05 < pose.x_m < 0.15


def test_describe_reports_the_final_pose_as_plain_data():
    backend, _ = run_text("turn left")
    described = backend.describe()["pose"]
    assert described["theta_rad"] == pytest.approx(0.8)
    assert described["state"] == "STAND" and described["posture"] == "STAND"


def test_echo_prints_the_lab_simulator_lines_after_each_command():
    clock = FakeClock()
    lines: list[str] = []
    backend = SimBackend(clock=clock, echo=lines.append)
    compiled = LanguageToTree(parser=MockParser(), backend=backend, clock=clock).compile(
        "move forward and sit")
    Executive(backend=backend, clock=clock).run(compiled.root)
    backend.stop()
    assert lines == [
        "pose x=0.20, y=0.00, theta=0.00, state=STAND",
        "pose x=0.20, y=0.00, theta=0.00, state=SIT",
        "pose x=0.20, y=0.00, theta=0.00, state=STOP",
    ]


def test_silent_by_default(capsys):
    run_text("move forward")
    assert capsys.readouterr().out == ""
