"""The Pupper v3 backend's decisions on the fake clock: what it asks the robot, in which order, and
when it may call a command done. The same facts across processes: tests/test_pupper_v3.py."""

from __future__ import annotations

import json

import pytest

from pupper_bt.backends.pupper_v3 import PupperV3Backend
from pupper_bt.clock import FakeClock
from pupper_bt.commands import DEFAULT_CONFIG_PATH, load_config
from pupper_bt.compiler import build_tree
from pupper_bt.errors import ConfigError
from pupper_bt.executive import Executive
from pupper_bt.sanitize import sanitize_commands
from tests.pupper_v3_fake import FakeLink


def robot(*, config=None, layout=None, **link_options):
    clock = FakeClock()
    config = (config or load_config()).for_robot("pupper-v3")
    if layout is not None:
        profile = config.robot.profile.model_copy(update={"layout": layout})
        config = config.model_copy(update={"robot": config.robot.model_copy(update={"profile": profile})})
    link = FakeLink(clock=clock, profile=config.robot.profile,
                    answer_delay_s=link_options.pop("answer_delay_s", 0.0))
    for name, value in link_options.items():  # how this robot differs (no animation node, ...)
        setattr(link, name, value)
    backend = PupperV3Backend(clock=clock, config=config, link=link)
    backend.connect()
    return clock, backend, link


def run(clock, backend, names, *, at=None, config=None):
    """Run ``names`` as one plan; ``at(now)`` is called after every tick (to act on the robot)."""
    root = build_tree(names, backend=backend, clock=clock, config=config or backend.config)
    on_tick = (lambda _root: at(clock.now())) if at else None
    return Executive(backend=backend, clock=clock, rate_hz=20, on_tick=on_tick).run(root)


def test_stand_activates_walking_strictly_and_confirms_before_the_first_twist():
    clock, backend, link = robot()
    report = run(clock, backend, ["STAND", "MOVE_FORWARD"])
    assert report.status == "SUCCESS", report.reason
    switch = link.first("switch")
    assert link.log[switch][2:] == (("neural_controller",), (), True)  # strict, nothing else active
    assert link.log[switch] [1] < link.log[link.first("twist")][1]
    # confirmed by list_controllers after the switch, then the 2 s fade-in before walking
    assert any(e[0] == "list" for e in link.log[switch:link.first("twist")])
    assert link.log[link.first("twist")][1] - link.log[switch][1] >= 2.0
    assert link.log[link.first("twist")][2:] == (0.4, 0.0)
    assert link.log[-1][0] == "list" or link.log[-1][2:] == (0.0, 0.0)


def test_a_motion_on_a_robot_that_is_not_standing_fails_without_moving():
    clock, backend, link = robot()
    report = run(clock, backend, ["MOVE_FORWARD"])
    assert report.status == "FAILURE"
    assert "neural_controller is inactive, not active" in report.reason and "STAND first" in report.reason
    assert not any(e[0] == "twist" and (e[2] or e[3]) for e in link.log)


def test_sit_plays_its_animation_for_its_whole_duration_then_walking_re_stands():
    clock, backend, link = robot()
    report = run(clock, backend, ["STAND", "SIT", "TURN_LEFT"])
    assert report.status == "SUCCESS", report.reason
    sit = next(o for o in report.outcomes if o.command == "SIT")
    assert sit.elapsed_s >= 394 / 40 + 1.0  # frames / 40 fps + the 1 s blend; no completion signal
    animation = link.log[link.first("animation")]
    assert animation[2] == "stand_sit_stand_recording_2025-09-03_12-46-36_0"
    switches = [e for e in link.log if e[0] == "switch"]
    assert len(switches) == 2  # STAND, then the re-stand the turn needed after the animation
    assert set(switches[1][3]) == set(backend.profile.animation_controllers)
    assert switches[1][1] > animation[1] + sit.elapsed_s - 0.1
    assert link.log[link.first("twist")][2:] == (0.0, 0.8)


def test_an_animation_the_robot_never_starts_fails():
    clock, backend, link = robot(animation_node=False)
    report = run(clock, backend, ["STAND", "SIT"])
    assert report.status == "FAILURE" and "animation_select" in report.reason
    assert not any(e[0] == "animation" for e in link.log)


def test_an_emergency_stop_mid_walk_fails_the_plan_and_stand_cannot_undo_it():
    clock, backend, link = robot()
    pressed = []

    def press(now):  # 0.3 s into the walk, someone presses the joystick's e-stop
        walked = [e[1] for e in link.log if e[0] == "twist" and e[2]]
        if walked and now - walked[0] > 0.3 and not pressed:
            pressed.append(now)
            link.press_estop()

    report = run(clock, backend, ["STAND", "MOVE_FORWARD", "MOVE_FORWARD"], at=press)
    assert pressed and report.status == "FAILURE"
    assert "emergency stop" in report.reason and report.failed.command == "MOVE_FORWARD"
    assert report.failed.index == 1  # the second MOVE_FORWARD never ran
    assert link.log[-1][0] == "twist" and link.log[-1][2:] == (0.0, 0.0)
    again = run(clock, backend, ["STAND"])
    assert again.status == "FAILURE" and "joystick" in again.reason
    assert [e for e in link.log if e[0] == "switch"][1:] == []


def test_a_joystick_takeover_mid_walk_fails_the_plan():
    clock, backend, link = robot()

    def joystick(now):
        if any(e[0] == "twist" and e[2] for e in link.log) and not link.teleop:
            link.take_joystick()

    report = run(clock, backend, ["STAND", "MOVE_FORWARD"], at=joystick)
    assert report.status == "FAILURE" and "/teleop_cmd_vel" in report.reason
    assert "joystick" in report.reason


def test_our_input_never_winning_the_mux_is_not_success():
    clock, backend, link = robot()
    link.take_joystick()  # someone holds the stick before we start: the mux keeps them
    link._source = ("/teleop_cmd_vel", -5.0)  # reported long before we started publishing
    report = run(clock, backend, ["STAND", "MOVE_FORWARD"])
    assert report.status == "FAILURE" and "never" in report.reason and "cmd_vel_mux" in report.reason


def test_a_silent_imu_means_the_robot_is_gone():
    clock, backend, link = robot()

    def unplug(now):
        if now > 2.5 and link.imu_stopped_at is None:
            link.imu_stopped_at = now

    report = run(clock, backend, ["STAND", "MOVE_FORWARD", "MOVE_FORWARD", "MOVE_FORWARD"], at=unplug)
    assert report.status == "FAILURE" and "stopped reporting" in report.reason


def test_a_refused_strict_switch_fails_stand():
    clock, backend, link = robot(switch_ok=False)
    report = run(clock, backend, ["STAND"])
    assert report.status == "FAILURE" and "refused" in report.reason


def test_a_controller_manager_that_does_not_answer_fails_in_time():
    clock, backend, link = robot(answer_delay_s=60.0)
    report = run(clock, backend, ["STAND"])
    assert report.status == "FAILURE" and "did not answer within 2 s" in report.reason
    assert report.elapsed_s < 3.0


def test_stop_is_zero_velocity_and_done_only_when_something_listens():
    clock, backend, link = robot()
    assert run(clock, backend, ["STOP"]).status == "SUCCESS"
    assert link.log[-1][2:] == (0.0, 0.0)
    link.mux_running = False
    report = run(clock, backend, ["STOP"])
    assert report.status == "FAILURE" and "nothing listens on /llm_cmd_vel" in report.reason


def test_a_command_the_robot_cannot_do_is_never_success_whatever_tree_asked():
    clock, backend, link = robot()
    backend.start("WAVE", load_config().spec("WAVE"))  # a tree built from the simulator's config
    progress = backend.poll("WAVE")
    assert progress.state.value == "FAILED" and "Pupper v3 has no wave" in progress.message


def test_a_tree_from_the_simulators_config_still_walks_at_the_robots_speed():
    clock, backend, link = robot()
    sim = load_config()  # MOVE_FORWARD 0.2 m/s there: below the robot's floor
    report = run(clock, backend, ["STAND", "MOVE_FORWARD"], config=sim)
    assert report.status == "SUCCESS", report.reason
    assert link.log[link.first("twist")][2:] == (0.4, 0.0)


def test_wave_is_disabled_for_the_robot_with_its_reason():
    config = load_config().for_robot("pupper-v3")
    plan = sanitize_commands("WAVE", config=config)
    assert plan.names == ["STOP"]
    assert plan.reason.startswith("WAVE is disabled for the pupper-v3 robot: Pupper v3 has no wave")


def write(tmp_path, data):
    path = tmp_path / "commands_config.json"
    path.write_text(json.dumps(data))
    return path


@pytest.fixture()
def data():
    return json.loads(DEFAULT_CONFIG_PATH.read_text())


@pytest.mark.parametrize("command,field,value", [
    ("MOVE_FORWARD", "linear_x_mps", 0.2), ("MOVE_BACKWARD", "linear_x_mps", -0.3),
    ("TURN_LEFT", "angular_z_radps", 0.3), ("TURN_RIGHT", "angular_z_radps", -2.2)])
def test_speeds_outside_the_robots_band_are_refused_at_load(tmp_path, data, command, field, value):
    data["robots"]["pupper-v3"]["commands"][command][field] = value
    with pytest.raises(ConfigError, match=rf"robots\.pupper-v3\.commands\.{command}\.{field}: "
                                          rf"\|{abs(value)}\| .* outside pupper-v3's band"):
        load_config(write(tmp_path, data))


def test_a_config_command_gets_an_animation_and_a_longer_duration(tmp_path, data):
    data["commands"]["LIE_DOWN"] = {"kind": "high_level", "duration_s": 1.0, "timeout_s": 3.0,
                                    "phrases": ["lie down"]}
    plain = load_config(write(tmp_path, data)).for_robot("pupper-v3")
    assert not plain.is_enabled("LIE_DOWN") and "add robots.pupper-v3.commands.LIE_DOWN.animation" \
        in plain.refusal("LIE_DOWN")
    data["robots"]["pupper-v3"]["commands"]["LIE_DOWN"] = {
        "animation": "lie_sit_lie_recording_2025-09-03_12-44-08_0", "frames": 374}
    config = load_config(write(tmp_path, data)).for_robot("pupper-v3")
    assert config.spec("LIE_DOWN").duration_s == pytest.approx(374 / 40 + 1.0)
    data["commands"]["MOVE_FORWARD"]["duration_s"] = 3.5  # motions keep the 3 s cap
    with pytest.raises(ConfigError, match=r"MOVE_FORWARD\.duration_s: 3\.5 s is above the limit 3\.0 s"):
        load_config(write(tmp_path, data))


def test_the_no_mux_layout_says_it_is_not_kill_safe():
    clock, backend, link = robot(layout="no-mux")
    assert not backend.profile.kill_safe and "NOT kill-safe" in backend.profile.layout_note()
    assert backend.profile.motion_topic == "/cmd_vel"
    report = run(clock, backend, ["STAND", "MOVE_FORWARD"])
    assert report.status == "SUCCESS", report.reason


def test_a_pre_empted_animation_is_recorded_as_playing_to_its_end():
    clock, backend, link = robot()
    backend.start("SIT")
    for _ in range(10):
        clock.advance(0.05)
        assert backend.poll("SIT").state.value == "RUNNING"
    backend.cancel("SIT")  # Ctrl+C during the trick: Pupper v3 has no way to interrupt one
    assert "the animation plays to its end (Pupper v3 cannot interrupt one)" in backend.record[-1]
    assert link.log[-1][0] == "twist" and link.log[-1][2:] == (0.0, 0.0)
    assert backend.events[-1] == "stop"
