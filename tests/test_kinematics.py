"""The shared kinematic model, on explicit timestamps (a FakeClock's), no ROS."""

from __future__ import annotations

import dataclasses
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pupper_bt.clock import FakeClock
from pupper_bt.kinematics import STALE_AFTER_S, KinematicModel, Posture, Segment, wrap_angle


def drive(model: KinematicModel, clock: FakeClock, v: float, w: float, duration_s: float,
          *, republish_s: float = 0.05) -> None:
    """Send (v, w) every ``republish_s`` for ``duration_s``, as the ROS bridge does, then zero."""
    end = clock.now() + duration_s
    while clock.now() < end - 1e-12:
        model.command_velocity(linear_x_mps=v, angular_z_radps=w, now_s=clock.now())
        clock.advance(min(republish_s, end - clock.now()))
    model.command_velocity(linear_x_mps=0.0, angular_z_radps=0.0, now_s=clock.now())


def test_starts_standing_at_the_origin_and_prints_the_lab_line():
    pose = KinematicModel(start_s=0.0).pose(0.0)
    assert (pose.x_m, pose.y_m, pose.theta_rad) == (0.0, 0.0, 0.0)
    assert pose.state == "STAND" and pose.posture is Posture.STAND and not pose.stopped
    assert pose.line == "pose x=0.00, y=0.00, theta=0.00, state=STAND"


def test_pose_is_frozen():
    pose = KinematicModel().pose(0.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        pose.x_m = 1.0  # type: ignore[misc]


def test_forward_integrates_speed_times_duration(clock):
    model = KinematicModel(start_s=clock.now())
    drive(model, clock, 0.2, 0.0, 1.0)
    pose = model.pose(clock.now())
    assert pose.x_m == pytest.approx(0.2, abs=1e-9)
    assert pose.y_m == pytest.approx(0.0, abs=1e-12)
    assert not pose.moving


def test_turn_left_grows_theta_and_turn_right_shrinks_it(clock):
    model = KinematicModel(start_s=clock.now())
    drive(model, clock, 0.0, 0.8, 1.0)
    assert model.pose(clock.now()).theta_rad == pytest.approx(0.8)
    drive(model, clock, 0.0, -0.8, 2.0)
    assert model.pose(clock.now()).theta_rad == pytest.approx(-0.8)


def test_forward_after_a_quarter_turn_moves_along_y(clock):
    model = KinematicModel(start_s=clock.now())
    drive(model, clock, 0.0, math.pi / 2, 1.0)
    drive(model, clock, 0.5, 0.0, 2.0)
    pose = model.pose(clock.now())
    assert pose.x_m == pytest.approx(0.0, abs=1e-9)
    assert pose.y_m == pytest.approx(1.0)


def test_arc_is_integrated_exactly_whatever_the_step():
    # A full circle of radius v/w brings the robot back to the start, however coarsely sampled.
    for step in (0.001, 0.1, 0.45):
        clock = FakeClock()
        model = KinematicModel(start_s=0.0)
        drive(model, clock, 0.3, 0.6, 2 * math.pi / 0.6, republish_s=step)
        pose = model.pose(clock.now())
        assert pose.x_m == pytest.approx(0.0, abs=1e-9)
        assert pose.y_m == pytest.approx(0.0, abs=1e-9)


def test_a_velocity_older_than_half_a_second_means_zero(clock):
    model = KinematicModel(start_s=clock.now())
    model.command_velocity(linear_x_mps=0.2, angular_z_radps=0.0, now_s=clock.now())
    clock.advance(0.4)
    assert model.pose(clock.now()).linear_x_mps == 0.2
    clock.advance(5.0)  # the publisher died: nothing more arrives
    pose = model.pose(clock.now())
    assert pose.linear_x_mps == 0.0 and not pose.moving
    # It moved for exactly the staleness window, not for the 5.4 s that passed.
    assert pose.x_m == pytest.approx(0.2 * STALE_AFTER_S)


def test_staleness_boundary_is_exclusive():
    model = KinematicModel(start_s=0.0)
    model.command_velocity(linear_x_mps=0.2, angular_z_radps=0.0, now_s=0.0)
    assert model.pose(STALE_AFTER_S).linear_x_mps == 0.2
    assert model.pose(STALE_AFTER_S + 1e-6).linear_x_mps == 0.0


def test_stop_latches_zero_velocity_until_the_next_motion(clock):
    model = KinematicModel(start_s=clock.now())
    model.command_velocity(linear_x_mps=0.2, angular_z_radps=0.0, now_s=clock.now())
    clock.advance(0.1)
    assert model.high_level("STOP", now_s=clock.now())
    stopped_at = model.pose(clock.now()).x_m
    # Zero twists and posture commands do not release the latch.
    model.command_velocity(linear_x_mps=0.0, angular_z_radps=0.0, now_s=clock.now())
    model.high_level("STAND", now_s=clock.now())
    clock.advance(0.3)
    pose = model.pose(clock.now())
    assert pose.stopped and pose.x_m == stopped_at and not pose.moving
    assert pose.state == "STAND"  # the later posture command is what the state shows
    # A non-zero twist is the next motion: the latch goes.
    model.command_velocity(linear_x_mps=0.2, angular_z_radps=0.0, now_s=clock.now())
    clock.advance(0.2)
    pose = model.pose(clock.now())
    assert not pose.stopped and pose.x_m == pytest.approx(stopped_at + 0.04)


def test_state_shows_stop_until_motion_then_the_posture_again(clock):
    model = KinematicModel(start_s=clock.now())
    model.high_level("SIT", now_s=0.0)
    model.high_level("stop", now_s=0.0)  # case and spacing tolerated
    pose = model.pose(0.0)
    assert pose.state == "STOP" and pose.posture is Posture.SIT
    model.high_level(" stand ", now_s=0.0)
    model.high_level("STOP", now_s=0.0)
    model.command_velocity(linear_x_mps=0.0, angular_z_radps=0.5, now_s=0.0)
    assert model.pose(0.1).state == "STAND"


def test_postures_change_state_but_never_move(clock):
    model = KinematicModel(start_s=clock.now())
    for name in ("SIT", "WAVE", "STAND"):
        clock.advance(3.0)
        assert model.high_level(name, now_s=clock.now())
        pose = model.pose(clock.now())
        assert pose.state == name and (pose.x_m, pose.y_m, pose.theta_rad) == (0, 0, 0)


def test_unknown_high_level_commands_are_ignored(clock):
    model = KinematicModel(start_s=clock.now())
    model.high_level("SIT", now_s=0.0)
    assert not model.high_level("BACKFLIP", now_s=0.0)
    assert not model.high_level("", now_s=0.0)
    assert model.pose(0.0).state == "SIT"


def test_non_finite_velocity_counts_as_zero():
    model = KinematicModel(start_s=0.0)
    model.command_velocity(linear_x_mps=float("nan"), angular_z_radps=0.0, now_s=0.0)
    model.command_velocity(linear_x_mps=0.1, angular_z_radps=float("inf"), now_s=0.1)
    pose = model.pose(0.3)
    assert (pose.x_m, pose.y_m, pose.theta_rad) == (0.0, 0.0, 0.0) and not pose.moving


def test_time_never_runs_backwards():
    model = KinematicModel(start_s=10.0)
    model.command_velocity(linear_x_mps=0.2, angular_z_radps=0.0, now_s=10.0)
    x = model.pose(10.4).x_m
    assert model.pose(9.0).x_m == x  # an earlier timestamp is "now", not a rewind
    assert model.pose(float("nan")).x_m == x


def test_theta_wraps_into_minus_pi_to_pi(clock):
    model = KinematicModel(start_s=clock.now())
    drive(model, clock, 0.0, 1.0, 4.0)  # 4 rad counter-clockwise
    assert model.pose(clock.now()).theta_rad == pytest.approx(4.0 - 2 * math.pi)
    # The segment keeps the whole turn: a report says +4.00 rad, not -2.28.
    assert model.segments()[-1].turn_rad == pytest.approx(4.0)


def test_a_right_turn_reads_negative_theta_not_plus_5_48(clock):
    # The example: TURN_RIGHT for 1 s once showed +5.48 rad.
    model = KinematicModel(start_s=clock.now())
    drive(model, clock, 0.0, -0.8, 1.0)
    assert model.pose(clock.now()).theta_rad == pytest.approx(-0.8)
    assert model.pose(clock.now()).line == "pose x=0.00, y=0.00, theta=-0.80, state=STAND"


@pytest.mark.parametrize("theta, wrapped", [
    (math.pi, math.pi), (-math.pi, math.pi), (3 * math.pi, math.pi), (0.0, 0.0),
    (2 * math.pi - 0.8, -0.8), (-2 * math.pi + 0.1, 0.1),
])
def test_wrap_angle_is_half_open_at_minus_pi(theta, wrapped):
    assert wrap_angle(theta) == pytest.approx(wrapped)
    assert -math.pi < wrap_angle(theta) <= math.pi


NAMES = {(0.2, 0.0): "MOVE_FORWARD", (0.0, 0.8): "TURN_LEFT", (0.0, -0.8): "TURN_RIGHT"}


def test_each_motion_is_a_segment_in_the_body_frame_at_its_start(clock):
    model = KinematicModel(start_s=clock.now(), motion_names=NAMES)
    drive(model, clock, 0.0, -0.8, 1.0)     # face -0.8 rad
    drive(model, clock, 0.2, 0.0, 1.0)      # then forward: world x and y both change
    turn, forward = model.segments()
    assert (turn.kind, turn.label, forward.label) == ("motion", "TURN_RIGHT", "MOVE_FORWARD")
    assert turn.turn_rad == pytest.approx(-0.8) and turn.forward_m == pytest.approx(0.0)
    assert forward.forward_m == pytest.approx(0.2) and forward.left_m == pytest.approx(0.0, abs=1e-12)
    assert forward.dx_m == pytest.approx(0.2 * math.cos(0.8))
    assert forward.dy_m == pytest.approx(-0.2 * math.sin(0.8))
    assert forward.start_s == pytest.approx(1.0) and forward.duration_s == pytest.approx(1.0)
    assert forward.start == turn.end
    assert model.counts()["segments_total"] == 2


def test_backward_after_a_half_turn_is_backward_in_the_body_frame(clock):
    # In world coordinates this motion is +x; for the robot it went backwards.
    model = KinematicModel(start_s=clock.now(), motion_names=NAMES)
    drive(model, clock, 0.0, math.pi, 1.0)
    drive(model, clock, -0.2, 0.0, 1.0)
    back = model.segments()[-1]
    assert back.dx_m == pytest.approx(0.2) and back.forward_m == pytest.approx(-0.2)
    assert back.label == "v=-0.20 w=+0.00"  # not a velocity the model was told a name for


def test_resends_of_one_velocity_are_one_segment_and_a_stale_one_ends_when_it_went_stale(clock):
    model = KinematicModel(start_s=clock.now(), motion_names=NAMES)
    for _ in range(10):                       # the bridge re-sends at 20 Hz
        model.command_velocity(linear_x_mps=0.2, angular_z_radps=0.0, now_s=clock.now())
        clock.advance(0.05)
    clock.advance(3.0)                        # then the publisher dies
    (segment,) = model.segments(now_s=clock.now())
    assert segment.end_s == pytest.approx(0.45 + STALE_AFTER_S)
    assert segment.forward_m == pytest.approx(0.2 * (0.45 + STALE_AFTER_S))


def test_a_running_segment_reads_up_to_now(clock):
    model = KinematicModel(start_s=clock.now(), motion_names=NAMES)
    model.command_velocity(linear_x_mps=0.2, angular_z_radps=0.0, now_s=0.0)
    model.pose(0.25)
    (segment,) = model.segments()
    assert segment.end_s is None and segment.forward_m == pytest.approx(0.05)


def test_wave_is_a_timed_gesture_that_returns_to_stand(clock):
    model = KinematicModel(start_s=0.0)  # the packaged WAVE: a 2 s gesture
    model.high_level("WAVE", now_s=1.0)
    assert model.pose(2.9).state == "WAVE"
    assert model.pose(3.0).state == "STAND" and model.pose(3.0).posture is Posture.STAND
    (wave,) = model.segments()
    assert (wave.kind, wave.label, wave.start_s, wave.end_s) == ("high_level", "WAVE", 1.0, 3.0)


def test_stop_cuts_a_wave_short_and_a_sit_replaces_it():
    model = KinematicModel(start_s=0.0)  # the packaged WAVE: a 2 s gesture
    model.high_level("WAVE", now_s=0.0)
    model.high_level("STOP", now_s=0.5)
    pose = model.pose(0.6)
    assert pose.state == "STOP" and pose.posture is Posture.STAND
    assert model.segments()[0].end_s == 0.5
    model.high_level("WAVE", now_s=1.0)
    model.high_level("SIT", now_s=1.5)
    assert model.pose(5.0).state == "SIT"


def test_a_sitting_robot_ignores_velocity_and_says_so(clock):
    model = KinematicModel(start_s=clock.now(), motion_names=NAMES)
    model.high_level("SIT", now_s=clock.now())
    drive(model, clock, 0.2, 0.0, 1.0)
    pose = model.pose(clock.now())
    assert (pose.x_m, pose.y_m, pose.theta_rad) == (0.0, 0.0, 0.0) and not pose.moving
    sit, ignored = model.segments()
    assert (ignored.kind, ignored.label, ignored.reason) == ("ignored", "MOVE_FORWARD", "sitting")
    assert ignored.forward_m == 0.0 and ignored.end_s == pytest.approx(1.0)
    counts = model.counts()
    assert counts["ignored_sitting"] == counts["nonzero_velocity_commands"] == 20
    # STAND, and the same command moves it.
    model.high_level("STAND", now_s=clock.now())
    drive(model, clock, 0.2, 0.0, 1.0)
    assert model.pose(clock.now()).x_m == pytest.approx(0.2)
    assert model.segments()[-1].kind == "motion"


def test_sitting_down_mid_motion_ends_the_motion_there(clock):
    model = KinematicModel(start_s=0.0, motion_names=NAMES)
    model.command_velocity(linear_x_mps=0.2, angular_z_radps=0.0, now_s=0.0)
    model.high_level("SIT", now_s=0.25)
    model.command_velocity(linear_x_mps=0.2, angular_z_radps=0.0, now_s=0.3)
    assert model.pose(1.0).x_m == pytest.approx(0.05)


def test_counts_are_never_truncated(clock):
    # The old report kept only the last 20 high-level commands; counts go on.
    model = KinematicModel(start_s=0.0, keep_segments=5)
    for i in range(30):
        model.high_level(("SIT", "STAND")[i % 2], now_s=float(i))
    model.high_level("BACKFLIP", now_s=31.0)
    counts = model.counts()
    assert counts["high_level_total"] == 30 and counts["high_level_counts"] == {"SIT": 15, "STAND": 15}
    assert counts["unknown_high_level"] == 1 and counts["segments_total"] == 30
    assert [s.index for s in model.segments()] == [26, 27, 28, 29, 30]
    assert [s.index for s in model.segments(after=28)] == [29, 30]


def test_segments_round_trip_through_plain_data(clock):
    model = KinematicModel(start_s=0.0, motion_names=NAMES)
    drive(model, clock, 0.2, 0.8, 1.0)
    segment = model.segments()[0]
    data = segment.to_dict()
    assert data["forward_m"] == pytest.approx(segment.forward_m) and data["label"] == "v=+0.20 w=+0.80"
    assert Segment.from_dict(data) == segment


def test_to_dict_is_plain_data():
    data = KinematicModel().pose(0.0).to_dict()
    assert data["posture"] == "STAND" and data["state"] == "STAND"
    assert set(data) >= {"x_m", "y_m", "theta_rad", "stopped", "linear_x_mps", "angular_z_radps"}


def test_stale_after_must_be_positive():
    with pytest.raises(ValueError):
        KinematicModel(stale_after_s=0.0)


@settings(max_examples=60, deadline=None)
@given(
    v=st.floats(-1.0, 1.0), w=st.floats(-3.0, 3.0), duration=st.floats(0.0, 3.0),
    step=st.sampled_from([0.01, 0.05, 0.1, 0.3]),
)
def test_distance_travelled_never_exceeds_speed_times_time(v, w, duration, step):
    clock = FakeClock()
    model = KinematicModel(start_s=0.0)
    drive(model, clock, v, w, duration, republish_s=step)
    pose = model.pose(clock.now() + 10.0)
    assert math.hypot(pose.x_m, pose.y_m) <= abs(v) * duration + 1e-9
    assert not pose.moving and -math.pi < pose.theta_rad <= math.pi


def test_simulator_integrates_from_when_a_twist_arrived_not_when_its_callback_ran():
    """A busy CPU delays the callback; DDS's receive stamp keeps the motion its real length."""
    import time as wall

    from pupper_bt import FakeClock, MonotonicClock
    from pupper_bt.ros2.sim_node import PupperSim

    sim = PupperSim(clock=MonotonicClock())
    now = MonotonicClock().now()
    arrived = sim._arrival({"received_timestamp": wall.time_ns() - 200_000_000})
    assert now - 0.3 < arrived < now - 0.1                # 200 ms ago, on our clock
    assert sim._arrival({"received_timestamp": wall.time_ns() - 5_000_000_000}) >= now  # implausible
    assert sim._arrival(None) >= now
    fake = PupperSim(clock=FakeClock(7.0))
    assert fake._arrival({"received_timestamp": wall.time_ns()}) == 7.0   # only on the wall clock
