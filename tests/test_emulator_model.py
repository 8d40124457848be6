"""The emulated Pupper v3 without ROS: each rule of the robot's software, on explicit times.

The cross-process tests (tests/test_emulator.py) prove the same facts over real DDS; these pin the
rules exactly (no timing slack), so a drift from the robot's code shows up here first.
"""

from __future__ import annotations

import json

import pytest

from pupper_bt.emulator import EmulatedRobot, Velocity, load_animations, load_profile
from pupper_bt.emulator.controllers import BEST_EFFORT, STRICT
from pupper_bt.emulator.profile import PROFILE_PATH
from pupper_bt.errors import ConfigError

SNEEZE = "sneeze_recording_2025-09-04_16-13-54_0"
SIT = "stand_sit_stand_recording_2025-09-03_12-46-36_0"


def make(layout: str = "mux", now_s: float = 0.0) -> EmulatedRobot:
    profile = load_profile().with_options(layout=layout)
    return EmulatedRobot(profile=profile, now_s=now_s,
                         animations=load_animations(profile.animations_dir, profile.joints))


def run_for(robot: EmulatedRobot, start_s: float, end_s: float, step_s: float = 0.02) -> None:
    t = start_s
    while t < end_s - 1e-9:
        t = min(t + step_s, end_s)
        robot.step(now_s=t)


def activate(robot: EmulatedRobot, now_s: float) -> None:
    result, _ = robot.switch(activate=["neural_controller"], deactivate=[], strictness=STRICT,
                             now_s=now_s)
    assert result.ok, result


# -- cmd_vel_mux ------------------------------------------------------------------------------
def test_mux_priority_teleop_over_llm_over_person_following():
    robot = make()
    robot.mux_input(topic="/person_following_cmd_vel", velocity=Velocity(0.1), now_s=0.0)
    assert robot.mux_tick(now_s=0.05)[0] == Velocity(0.1)
    robot.mux_input(topic="/llm_cmd_vel", velocity=Velocity(0.4), now_s=0.06)
    assert robot.mux_tick(now_s=0.10)[0] == Velocity(0.4)
    robot.mux_input(topic="/teleop_cmd_vel", velocity=Velocity(0.7), now_s=0.11)
    publish, events = robot.mux_tick(now_s=0.15)
    assert publish == Velocity(0.7) and robot.mux.active_source == "/teleop_cmd_vel"
    assert "[cmd_vel_mux] Active source: /teleop_cmd_vel" in events


def test_mux_joystick_inside_the_deadband_is_no_activity_but_llm_zeros_are():
    robot = make()
    robot.mux_input(topic="/teleop_cmd_vel", velocity=Velocity(0.05, 0.0, -0.05), now_s=0.0)
    assert robot.mux_tick(now_s=0.05) == (None, [])  # not active: nothing at all
    robot.mux_input(topic="/llm_cmd_vel", velocity=Velocity(), now_s=0.06)
    publish, _ = robot.mux_tick(now_s=0.10)
    assert publish == Velocity() and robot.mux.active_source == "/llm_cmd_vel"


def test_mux_times_out_after_500_ms_publishes_one_zero_then_nothing():
    robot = make()
    robot.mux_input(topic="/llm_cmd_vel", velocity=Velocity(0.4), now_s=1.0)
    assert robot.mux_tick(now_s=1.50)[0] == Velocity(0.4)  # exactly 0.5 s: not yet (strict >)
    publish, events = robot.mux_tick(now_s=1.55)
    assert publish == Velocity() and robot.mux.active_source == "none"
    assert events == ["[cmd_vel_mux] Input /llm_cmd_vel timed out",
                      "[cmd_vel_mux] Active source: none"]
    assert robot.mux_tick(now_s=1.60) == (None, [])


def test_no_mux_layout_has_no_mux_and_walking_is_on():
    robot = make("no-mux")
    assert robot.mux is None and robot.cm.is_active("neural_controller")
    assert robot.legs(0.5) == "init" and robot.legs(2.0) == "walking"


# -- neural_controller ------------------------------------------------------------------------
def test_inactive_controller_ignores_twists_and_activation_forgets_them():
    robot = make()
    robot.cmd_vel(velocity=Velocity(0.5), now_s=0.0)
    run_for(robot, 0.0, 1.0)
    assert (robot.x_m, robot.legs(1.0)) == (0.0, "damped")
    activate(robot, 1.0)
    run_for(robot, 1.0, 4.0)
    assert robot.x_m == 0.0 and robot.walking_controller().command == Velocity()


def test_activation_is_1_s_to_the_pose_then_1_s_fade_in_then_the_held_twist():
    robot = make()
    activate(robot, 10.0)
    robot.cmd_vel(velocity=Velocity(0.5), now_s=10.1)  # during init: read once init is over
    run_for(robot, 10.0, 11.0)
    assert robot.x_m == 0.0 and robot.legs(10.99) == "init"
    run_for(robot, 11.0, 12.0)
    # The fade ramps 0 -> 1 over the second: about half the distance of full speed.
    assert robot.x_m == pytest.approx(0.25, abs=0.02) and robot.legs(11.5) == "fade_in"
    run_for(robot, 12.0, 22.0)  # no Twist for 10 s: still walking at the held 0.5 m/s
    assert robot.legs(22.0) == "walking" and robot.velocity == Velocity(0.5)
    assert robot.x_m == pytest.approx(0.25 + 5.0, abs=0.03)


def test_emergency_stop_latches_while_active_until_reactivated():
    robot = make()
    activate(robot, 0.0)
    robot.cmd_vel(velocity=Velocity(0.5), now_s=0.0)
    run_for(robot, 0.0, 3.0)
    assert robot.emergency_stop(now_s=3.0) == ["[neural_controller] Emergency stop triggered"]
    x = robot.x_m
    robot.cmd_vel(velocity=Velocity(0.6), now_s=3.1)
    run_for(robot, 3.0, 5.0)
    assert robot.x_m == x and robot.legs(5.0) == "estop"
    assert robot.cm.is_active("neural_controller")  # the controller_manager still says active
    result, _ = robot.switch(activate=["neural_controller"], deactivate=["neural_controller"],
                             strictness=STRICT, now_s=5.0)  # a restart re-activates it
    assert result.ok and robot.legs(5.5) == "init" and not robot.walking_controller().estop


def test_emergency_stop_does_not_stop_an_animation():
    robot = make()
    robot.select_animation(name=SNEEZE, now_s=0.0)
    events = robot.emergency_stop(now_s=0.5)
    assert "nothing changes" in events[0] and robot.legs(0.5) == "animation"


def test_joystick_estop_button_deactivates_all_and_start_reactivates_walking():
    robot = make()
    assert robot.joy(buttons=[0] * 13, now_s=0.0) == []
    actions = robot.joy(buttons=[1 if i == 12 else 0 for i in range(13)], now_s=0.1)
    assert actions[0] == ("estop",) and actions[1][0] == "switch" and actions[1][1] == []
    assert robot.joy(buttons=[1 if i == 12 else 0 for i in range(13)], now_s=0.2) == []  # held
    actions = robot.joy(buttons=[1 if i == 9 else 0 for i in range(13)], now_s=0.3)
    assert actions == [("switch", ["neural_controller"],
                        ["neural_controller_three_legged", "forward_kp_controller",
                         "forward_kd_controller", "forward_position_controller"])]


# -- controller_manager -----------------------------------------------------------------------
def test_strict_switch_refuses_the_whole_request_on_any_problem():
    robot = make()
    cm = robot.cm
    assert cm.switch(activate=["walk"], deactivate=[], strictness=STRICT).message == (
        "Could not activate controller with name 'walk' because no controller with this name "
        "exists")
    refused = cm.switch(activate=["neural_controller"], deactivate=["forward_kp_controller"],
                        strictness=STRICT)
    assert not refused.ok and "can not be deactivated since it is not active" in refused.message
    assert not cm.is_active("neural_controller")  # nothing switched
    assert cm.switch(activate=["neural_controller"], deactivate=[], strictness=STRICT).ok
    again = cm.switch(activate=["neural_controller"], deactivate=[], strictness=STRICT)
    assert (again.ok, again.message) == (False, "Controller with name 'neural_controller' is "
                                                "already active.")
    conflict = cm.switch(activate=["forward_position_controller"], deactivate=[], strictness=STRICT)
    assert not conflict.ok and "is currently claimed by another controller" in conflict.message
    swap = cm.switch(activate=["forward_position_controller"], deactivate=["neural_controller"],
                     strictness=STRICT)
    assert swap.ok and cm.states()["forward_position_controller"] == "active"


def test_best_effort_drops_what_cannot_be_done():
    cm = make().cm
    result = cm.switch(activate=["neural_controller", "nope"], deactivate=["forward_kp_controller"],
                       strictness=BEST_EFFORT)
    assert result.ok and result.activated == ("neural_controller",) and result.deactivated == ()
    nothing = cm.switch(activate=["neural_controller"], deactivate=[], strictness=BEST_EFFORT)
    assert nothing.ok and nothing.message.startswith("After checking the controllers, no")
    assert not cm.switch(activate=["nope"], deactivate=[], strictness=BEST_EFFORT).ok
    # Interface conflicts fail whatever the strictness.
    assert not cm.switch(activate=["neural_controller_three_legged"], deactivate=[],
                         strictness=BEST_EFFORT).ok


def test_list_controllers_reports_states_types_and_claims():
    robot = make()
    activate(robot, 0.0)
    infos = {i.name: i for i in robot.list_controllers(now_s=0.0)[0]}
    assert infos["neural_controller"].state == "active"
    assert infos["neural_controller"].type == "neural_controller/NeuralController"
    assert len(infos["neural_controller"].claimed_interfaces) == 12 * 5
    assert infos["forward_kp_controller"].claimed_interfaces == ()
    assert infos["imu_sensor_broadcaster"].state == "active"


# -- animation_controller_py ------------------------------------------------------------------
def test_animation_lasts_blend_plus_frames_at_40_fps_and_takes_over_the_legs():
    robot = make()
    activate(robot, 0.0)
    run_for(robot, 0.0, 3.0)
    robot.select_animation(name=SIT, now_s=3.0)
    assert robot.player.duration_s(SIT) == pytest.approx(1.0 + 394 / 40.0)  # 10.85 s
    assert robot.cm.states()["neural_controller"] == "inactive"
    assert all(robot.cm.is_active(n) for n in robot.profile.forward_controllers)
    run_for(robot, 3.0, 3.0 + 10.84)
    assert robot.legs(3.0 + 10.84) == "animation" and robot.counts["animations_completed"] == 0
    events = robot.step(now_s=3.0 + 10.86)
    assert f"[animation_controller_py] Animation '{SIT}' completed" in events
    assert robot.legs(14.0) == "hold"  # no completion signal; walking must be re-activated


def test_unknown_animation_is_logged_and_ignored():
    robot = make()
    activate(robot, 0.0)
    assert robot.select_animation(name="wave", now_s=1.0) == [
        "[animation_controller_py] Animation 'wave' not found"]
    assert robot.cm.is_active("neural_controller") and robot.player.current is None


def test_shipped_animations_span_the_robots_durations():
    profile = load_profile()
    animations = load_animations(profile.animations_dir, profile.joints)
    durations = [1.0 + a.frames / 40.0 for a in animations.values()]
    assert min(durations) == pytest.approx(1.35) and max(durations) == pytest.approx(13.675)
    assert animations[SIT].frames == 394


def test_a_config_robot_section_renames_topics_and_picks_the_layout(tmp_path):
    path = tmp_path / "c.json"
    path.write_text(json.dumps({"robots": {"pupper-v3": {
        "layout": "no-mux", "topics": {"imu": "/imu", "mux_input": "/llm_cmd_vel"}}}}))
    profile = load_profile(path)
    assert profile.layout == "no-mux" and profile.topics["imu"] == "/imu"
    path.write_text(json.dumps({"robots": {"pupper-v3": {"topics": {"mux_input": "/mine"}}}}))
    with pytest.raises(ConfigError, match="is not a cmd_vel_mux input"):
        load_profile(path)
    assert json.loads(PROFILE_PATH.read_text())["mux"]["timeout_s"] == 0.5


def test_the_command_line_picks_the_layout_and_refuses_a_bad_animations_dir(tmp_path):
    from pupper_bt.emulator.__main__ import build, parse_args

    nodes = build(parse_args(["--no-mux", "--imu-rate", "260"]), echo=None)
    assert nodes.robot.layout == "no-mux" and nodes.profile.imu_hz == 260.0
    assert "layout=no-mux" in nodes.started_message
    with pytest.raises(ConfigError, match="no animation CSV files in .*: check --animations"):
        build(parse_args(["--animations", str(tmp_path)]), echo=None)
