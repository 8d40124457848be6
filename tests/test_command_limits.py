"""Physical limits outside any parser: commands_config.json is checked before anything runs.

Each bound breaks with a one-line ConfigError that names the field and the bound; the CLI exits 2
and the robot never receives anything. Issue 9, item 4.
"""

from __future__ import annotations

import json

import pytest

from pupper_bt import Command, ConfigError, load_config
from pupper_bt.commands import (CEILING_ANGULAR_RADPS, CEILING_LINEAR_MPS, DEFAULT_CONFIG_PATH,
                                DEFAULT_MAX_ANGULAR_RADPS, DEFAULT_MAX_LINEAR_MPS, MAX_DURATION_S)
from tests.conftest import run_cli


@pytest.fixture
def data():
    return json.loads(DEFAULT_CONFIG_PATH.read_text())


def write(tmp_path, data) -> str:
    path = tmp_path / "commands_config.json"
    path.write_text(json.dumps(data))
    return str(path)


def refuse(tmp_path, data, pattern):
    with pytest.raises(ConfigError, match=pattern) as info:
        load_config(write(tmp_path, data))
    assert "\n" not in str(info.value)
    return str(info.value)


def test_the_packaged_config_keeps_every_bound():
    config = load_config()
    assert config.limits.max_linear_mps == DEFAULT_MAX_LINEAR_MPS == 0.3
    assert config.limits.max_angular_radps == DEFAULT_MAX_ANGULAR_RADPS == 1.2
    assert config.spec("WAVE").duration_s == 2.0 and config.spec("WAVE").timeout_s == 4.0
    assert (CEILING_LINEAR_MPS, CEILING_ANGULAR_RADPS, MAX_DURATION_S) == (0.75, 2.1, 3.0)


@pytest.mark.parametrize("name,field,value,words", [
    ("MOVE_FORWARD", "linear_x_mps", -0.2, "positive"),      # forward cannot drive backward
    ("MOVE_BACKWARD", "linear_x_mps", 0.2, "negative"),
    ("TURN_LEFT", "angular_z_radps", -0.8, "positive"),      # left cannot turn right
    ("TURN_RIGHT", "angular_z_radps", 0.8, "negative"),
    ("MOVE_FORWARD", "angular_z_radps", 0.5, "0"),           # a move has no angular part
    ("TURN_LEFT", "linear_x_mps", 0.1, "0"),                 # a turn has no linear part
])
def test_the_command_name_fixes_the_direction(tmp_path, data, name, field, value, words):
    data["commands"][name][field] = value
    refuse(tmp_path, data, rf"field commands\.{name}\.{field}: {name} needs {field} {words}, not {value}")


def test_speeds_are_capped_by_default(tmp_path, data):
    data["commands"]["MOVE_FORWARD"]["linear_x_mps"] = 0.31
    refuse(tmp_path, data, r"MOVE_FORWARD\.linear_x_mps: \|0\.31\| m/s is above the limit 0\.3 m/s")
    data["commands"]["MOVE_FORWARD"]["linear_x_mps"] = 0.2
    data["commands"]["TURN_RIGHT"]["angular_z_radps"] = -1.3
    refuse(tmp_path, data, r"TURN_RIGHT\.angular_z_radps: .*above the limit 1\.2 rad/s")


def test_limits_can_be_raised_only_up_to_pupper_v3s_caps(tmp_path, data):
    data["limits"] = {"max_linear_mps": 0.75, "max_angular_radps": 2.1}
    data["commands"]["MOVE_FORWARD"]["linear_x_mps"] = 0.6
    data["commands"]["TURN_LEFT"]["angular_z_radps"] = 2.0
    config = load_config(write(tmp_path, data))
    assert config.spec("MOVE_FORWARD").linear_x_mps == 0.6
    data["limits"]["max_linear_mps"] = 0.8
    refuse(tmp_path, data, r"field limits\.max_linear_mps: 0\.8 m/s is outside \(0, 0\.75\]")
    data["limits"] = {"max_angular_radps": 2.5}
    refuse(tmp_path, data, r"field limits\.max_angular_radps: 2\.5 rad/s .*2\.1")
    data["limits"] = {"max_linear_mps": 0.5, "max_linear": 1}
    refuse(tmp_path, data, r"limits\.max_linear")


def test_duration_and_timeout(tmp_path, data):
    # Per kind: a motion keeps the 3 s cap; a gesture may be a recorded animation (up to 15 s).
    data["commands"]["MOVE_FORWARD"].update(duration_s=3.5, timeout_s=5.0)
    refuse(tmp_path, data, r"MOVE_FORWARD\.duration_s: 3\.5 s is above the limit 3\.0 s")
    data["commands"]["MOVE_FORWARD"].update(duration_s=1.0, timeout_s=3.0)
    data["commands"]["WAVE"].update(duration_s=3.5, timeout_s=5.0)
    assert load_config(write(tmp_path, data)).spec("WAVE").duration_s == 3.5
    data["commands"]["WAVE"].update(duration_s=15.5, timeout_s=20.0)
    refuse(tmp_path, data, r"WAVE\.duration_s: 15\.5 s is above the limit 15\.0 s")
    data["commands"]["WAVE"].update(duration_s=3.0, timeout_s=2.0)
    refuse(tmp_path, data, r"WAVE\.timeout_s: timeout_s \(2\.0\) must be at least duration_s \(3\.0\)")


@pytest.mark.parametrize("name", ["SIT", "STAND", "WAVE", "STOP"])
def test_postures_and_stop_carry_no_velocity_and_send_their_own_name(tmp_path, data, name):
    data["commands"][name]["linear_x_mps"] = 0.1
    refuse(tmp_path, data, rf"{name}\.linear_x_mps: a (high_level|stop) command carries no velocity")
    del data["commands"][name]["linear_x_mps"]
    data["commands"][name]["high_level"] = "STAND" if name != "STAND" else "SIT"
    refuse(tmp_path, data, rf"{name}\.high_level: the high-level string of {name} must be its own name")


def test_builtin_kinds_are_fixed(tmp_path, data):
    data["commands"]["SIT"] = dict(data["commands"]["MOVE_FORWARD"])
    refuse(tmp_path, data, r"SIT\.kind: .*high_level")
    data = json.loads(DEFAULT_CONFIG_PATH.read_text())
    data["commands"]["MOVE_FORWARD"] = dict(data["commands"]["SIT"], high_level=None)
    refuse(tmp_path, data, r"MOVE_FORWARD\.kind: MOVE_FORWARD is a motion")


@pytest.mark.parametrize("field", ["duration_s", "timeout_s", "linear_x_mps"])
def test_booleans_are_not_numbers(tmp_path, data, field):
    data["commands"]["MOVE_FORWARD"][field] = True
    refuse(tmp_path, data, rf"MOVE_FORWARD\.{field}: Input should be a valid number")


def test_max_commands_is_no_boolean(tmp_path, data):
    data["max_commands"] = True
    refuse(tmp_path, data, "max_commands: Input should be a valid integer")


def test_stop_cannot_be_removed(tmp_path, data):
    del data["commands"]["STOP"]
    refuse(tmp_path, data, "STOP cannot be removed")


def test_a_bad_config_runs_nothing_in_the_cli(tmp_path, data):
    data["commands"]["MOVE_FORWARD"]["linear_x_mps"] = 0.9
    path = write(tmp_path, data)
    result = run_cli("--config", path, "--text", "move forward", "--backend", "mock", "--no-history")
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "MOVE_FORWARD.linear_x_mps" in lines[0] and "0.3 m/s" in lines[0]
    assert "[MOCK PUPPER]" not in result.stdout


def test_command_values_for_config_defined_names():
    lie = Command("LIE_DOWN")
    assert lie is Command("LIE_DOWN") and lie == "LIE_DOWN" and not lie.builtin
    assert lie.spoken == "lie down" and str(lie) == "LIE_DOWN"
    assert Command.STOP.builtin and list(Command)[-1] is Command.STOP
    for bad in ("lie_down", "X", "LIE-DOWN", "A" * 33, ""):
        with pytest.raises(ValueError):
            Command(bad)


def test_a_motion_sends_no_high_level_string(tmp_path, data):
    data["commands"]["MOVE_FORWARD"]["high_level"] = "SIT"
    refuse(tmp_path, data, r"MOVE_FORWARD\.high_level: a motion command sends no high-level string")


def test_a_phrase_names_one_command(tmp_path, data):
    data["commands"]["SIT"]["phrases"] = ["sit down", "Hold  still"]
    refuse(tmp_path, data, r"commands\.(SIT|STOP)\.phrases: 'hold still' is already a phrase of (STOP|SIT)")
