"""The Pupper v3 emulator across processes: real rclpy, real DDS, one fact per test (slow: ~3 min).

Each test runs ``python -m pupper_bt.emulator`` and the driver (tests/emulator_driver.py: the
joystick, other programs, a service client and a wire witness) on a private ROS domain. Times are
CLOCK_MONOTONIC, the same clock in every process on the machine; the only waits are for observed
events, with deadlines far above what they take. Where a bound is asserted, it has the slack a
callback delayed by a loaded 2-core machine needs (see each test).
"""

from __future__ import annotations

import json

import pytest

from pupper_bt.emulator import load_animations, load_profile

from tests.emulator_fixture import emulator  # noqa: F401 - the fixture

pytest.importorskip("rclpy")

WALKING = "neural_controller"
SNEEZE = "sneeze_recording_2025-09-04_16-13-54_0"
# A timer or callback on a loaded 2-core machine was seen up to ~150 ms late.
LATE_S = 0.3


def walking(run) -> dict:
    """Activate walking (STRICT, as pupper_bt does) and wait until the policy has faded in."""
    answer = run.switch(activate=[WALKING])
    assert (answer["ok"], answer["message"]) == (True, ""), answer
    return run.wait_state(lambda s: s["legs"] == "walking", timeout_s=30)


def test_joystick_beats_the_llm_input_and_gives_it_back_500_ms_after_going_idle(emulator):
    run = emulator()
    walking(run)
    run.stream("/llm_cmd_vel", vx=0.4)
    state = run.wait_state(lambda s: s["active_source"] == "/llm_cmd_vel"
                           and s["held_command"] == [0.4, 0.0, 0.0])
    run.joystick(vx=0.7)
    state = run.wait_state(lambda s: s["held_command"] == [0.7, 0.0, 0.0])
    assert state["active_source"] == "/teleop_cmd_vel"
    assert {m["data"] for m in run.wire("active_source")} >= {"/llm_cmd_vel", "/teleop_cmd_vel"}
    # The stick centred: the mux forwards the joystick's zeros (the robot stops at once), but
    # zeros inside the deadband are no activity, so 500 ms later it hands /cmd_vel back to the
    # LLM's input.
    run.joystick_release()
    back = run.wait_state(lambda s: s["active_source"] == "/llm_cmd_vel")
    assert back["mux_inputs"]["/teleop_cmd_vel"]["active"] is False
    run.wait_state(lambda s: s["held_command"] == [0.4, 0.0, 0.0] and s["linear_x_mps"] == 0.4)
    # On the wire (one publisher, so in order): the stick's 0.7, its zeros, then the LLM's 0.4.
    speeds = [m["vx"] for m in run.wire("cmd_vel")]
    joystick_end = len(speeds) - 1 - speeds[::-1].index(0.7)
    after = speeds[joystick_end + 1:]
    assert after[0] == 0.0 and 0.4 in after and 0.7 not in after


def test_llm_input_stopping_zeroes_cmd_vel_after_the_500_ms_timeout(emulator):
    run = emulator()
    walking(run)
    run.stream("/llm_cmd_vel", vx=0.5)
    run.wait_state(lambda s: s["linear_x_mps"] == 0.5)
    run.stop_stream("/llm_cmd_vel")
    _, line = run.driver.wait_line(lambda l: l.startswith('{"topic": "cmd_vel"')
                                   and json.loads(l)["vx"] == 0.0)
    zero = json.loads(line)
    state = run.wait_state(lambda s: s["active_source"] == "none")
    last_input_s = state["mux_inputs"]["/llm_cmd_vel"]["last_activity_s"]
    # The mux drops an input > 0.5 s after its last message, checked every 50 ms.
    assert 0.5 <= zero["t"] - last_input_s <= 0.5 + 0.05 + LATE_S
    state = run.wait_state(lambda s: s["time_s"] > zero["t"] + 0.5)
    assert state["held_command"] == [0.0, 0.0, 0.0] and state["linear_x_mps"] == 0.0
    assert state["x_m"] == pytest.approx(run.wait_state(lambda s: True)["x_m"], abs=1e-9)


def test_no_mux_controller_holds_the_last_twist_with_no_timeout(emulator):
    run = emulator("--no-mux")
    assert run.list_controllers()[WALKING] == "active"  # the lab's layout: on from the start
    run.wait_state(lambda s: s["legs"] == "walking", timeout_s=30)
    run.joystick(vx=0.5)
    run.wait_state(lambda s: s["linear_x_mps"] == 0.5)
    run.joystick_off()  # nothing publishes /cmd_vel any more
    first = run.wait_state(lambda s: s["last_cmd_vel_s"] is not None
                           and s["time_s"] > s["last_cmd_vel_s"] + 0.1)
    later = run.wait_state(lambda s: s["time_s"] > first["last_cmd_vel_s"] + 2.0)
    assert later["last_cmd_vel_s"] == first["last_cmd_vel_s"]  # no Twist in 2 s...
    assert later["linear_x_mps"] == 0.5  # ...and it still walks at the last one
    walked = later["x_m"] - first["x_m"]
    assert walked == pytest.approx(0.5 * (later["time_s"] - first["time_s"]), rel=0.1)


def test_inactive_controller_ignores_twists_and_walks_only_after_init_and_fade_in(emulator):
    run = emulator()
    run.stream("/llm_cmd_vel", vx=0.5)
    state = run.wait_state(lambda s: s["cmd_vel_received"] >= 20)  # a second of Twists arrived
    assert state["controllers"][WALKING] == "inactive" and state["legs"] == "damped"
    assert state["x_m"] == 0.0 and state["linear_x_mps"] == 0.0
    assert run.switch(activate=[WALKING])["ok"]
    activated_s = run.wait_state(lambda s: s["legs"] != "damped")["recent_switches"][-1]["t"]
    moving = run.wait_state(lambda s: s["x_m"] > 0.0)
    # Nothing moves during the 1 s to the default pose; full speed only after the 1 s fade-in.
    assert moving["time_s"] - activated_s >= 1.0
    full = run.wait_state(lambda s: s["linear_x_mps"] == 0.5)
    assert full["time_s"] - activated_s >= 2.0 and full["legs"] == "walking"


def test_switch_and_list_services_follow_strict_semantics(emulator):
    run = emulator()
    states = run.list_controllers()
    assert [n for n, s in states.items() if s == "active"] == ["joint_state_broadcaster",
                                                              "imu_sensor_broadcaster"]
    unknown = run.switch(activate=["walk"])
    assert unknown["ok"] is False and "no controller with this name exists" in unknown["message"]
    refused = run.switch(activate=[WALKING], deactivate=["forward_kp_controller"])
    assert refused["ok"] is False and "not active" in refused["message"]
    assert run.list_controllers()[WALKING] == "inactive"  # STRICT: nothing switched
    activated = run.switch(activate=[WALKING])
    assert (activated["ok"], activated["message"]) == (True, "")
    assert run.list_controllers()[WALKING] == "active"
    again = run.switch(activate=[WALKING])
    assert again["ok"] is False and "already active" in again["message"]
    conflict = run.switch(activate=["forward_position_controller"])
    assert conflict["ok"] is False and "currently claimed" in conflict["message"]
    lenient = run.switch(activate=[WALKING], deactivate=["forward_kp_controller"],
                         strictness="BEST_EFFORT")
    assert lenient["ok"] is True and "no controllers need to be" in lenient["message"]


def test_animation_plays_for_its_duration_and_unknown_names_are_ignored(emulator):
    run = emulator()
    walking(run)
    run.animation("wave")
    run.emulator.wait_line(lambda l: l == "[animation_controller_py] Animation 'wave' not found",
                           since=0)
    state = run.wait_state(lambda s: s["animations_unknown"] == 1)
    assert state["controllers"][WALKING] == "active" and state["legs"] == "walking"
    profile = load_profile()
    frames = load_animations(profile.animations_dir, profile.joints)[SNEEZE].frames
    run.animation(SNEEZE)
    playing = run.wait_state(lambda s: s["animation"] is not None)
    assert playing["controllers"][WALKING] == "inactive"  # it took the legs over
    assert all(playing["controllers"][c] == "active" for c in profile.forward_controllers)
    started_s = playing["animation"]["started_s"]
    done = run.wait_state(lambda s: s["animations_completed"] == 1)
    # 1 s blend + 14 frames at 40 fps, ended by a 50 Hz control step (late on a loaded machine).
    assert 1.0 + frames / 40.0 <= done["time_s"] - started_s <= 1.0 + frames / 40.0 + LATE_S
    assert done["legs"] == "hold" and done["controllers"][WALKING] == "inactive"


def test_emergency_stop_damps_until_walking_is_reactivated(emulator):
    run = emulator()
    walking(run)
    run.stream("/llm_cmd_vel", vx=0.5)
    run.wait_state(lambda s: s["linear_x_mps"] == 0.5)
    run.emergency_stop()
    stopped = run.wait_state(lambda s: s["legs"] == "estop")
    assert stopped["linear_x_mps"] == 0.0 and stopped["controllers"][WALKING] == "active"
    later = run.wait_state(lambda s: s["time_s"] > stopped["time_s"] + 1.0)
    assert later["x_m"] == stopped["x_m"] and later["legs"] == "estop"  # Twists keep coming
    # A person re-activates (what the joystick's start button does: a switch that restarts it).
    assert run.switch(activate=[WALKING], deactivate=[WALKING])["ok"]
    run.wait_state(lambda s: s["legs"] == "walking" and s["linear_x_mps"] == 0.5, timeout_s=30)


def test_joystick_estop_button_deactivates_everything_and_start_reactivates(emulator):
    run = emulator()
    walking(run)
    run.estop_button()
    # joy_util_node publishes /emergency_stop and deactivates every controller (in either order).
    state = run.wait_state(lambda s: s["legs"] == "damped" and s["emergency_stops"] == 1)
    assert all(v == "inactive" for k, v in state["controllers"].items() if "broadcaster" not in k)
    run.release_button()
    state = run.wait_state(lambda s: s["controllers"][WALKING] == "active")
    assert state["legs"] == "init"


def test_imu_stream_at_a_realistic_rate(emulator):
    run = emulator()
    first = run.driver.wait_line(lambda l: l.startswith('{"topic": "imu"'))
    second = run.driver.wait_line(lambda l: l.startswith('{"topic": "imu"'))
    a, b = json.loads(first[1]), json.loads(second[1])
    rate_hz = (b["count"] - a["count"]) / (b["t"] - a["t"])
    assert rate_hz >= 30.0  # 100 Hz by default; a loaded machine delays some timer calls
    state = run.state()
    assert state["published"]["joint_states"] > 0
