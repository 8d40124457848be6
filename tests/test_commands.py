"""The command config: packaged defaults, validation errors that name the field, the JSON schema."""

from __future__ import annotations

import json

import pytest

from pupper_bt import Command, ConfigError, load_config
from pupper_bt.commands import DEFAULT_CONFIG_PATH


def test_packaged_config_matches_the_lab_mapping():
    config = load_config()
    assert config.max_commands == 8
    assert config.spec("MOVE_FORWARD").linear_x_mps == 0.20
    assert config.spec("MOVE_BACKWARD").linear_x_mps == -0.20
    assert config.spec("TURN_LEFT").angular_z_radps == 0.80
    assert config.spec("TURN_RIGHT").angular_z_radps == -0.80
    for name in ("SIT", "STAND", "WAVE", "STOP"):
        assert config.spec(name).high_level == name
    assert set(config.allowed) == {c.value for c in Command}


def write(tmp_path, data) -> str:
    path = tmp_path / "commands_config.json"
    path.write_text(json.dumps(data) if not isinstance(data, str) else data)
    return str(path)


@pytest.fixture
def data():
    return json.loads(DEFAULT_CONFIG_PATH.read_text())


def test_unknown_key_is_named(tmp_path, data):
    data["commands"]["SIT"]["speed"] = 3
    with pytest.raises(ConfigError, match=r"commands\.SIT\.speed"):
        load_config(write(tmp_path, data))


def test_bad_value_is_named(tmp_path, data):
    data["commands"]["MOVE_FORWARD"]["duration_s"] = -1
    with pytest.raises(ConfigError, match=r"MOVE_FORWARD\.duration_s"):
        load_config(write(tmp_path, data))


def test_timeout_shorter_than_duration_is_refused(tmp_path, data):
    data["commands"]["WAVE"]["timeout_s"] = 0.5
    with pytest.raises(ConfigError, match="timeout_s"):
        load_config(write(tmp_path, data))


def test_an_added_command_must_be_high_level_and_well_named(tmp_path, data):
    data["commands"]["BACKFLIP"] = dict(data["commands"]["SIT"])  # high_level "SIT": not its own name
    with pytest.raises(ConfigError, match=r"commands\.BACKFLIP\.high_level: .*own name 'BACKFLIP'"):
        load_config(write(tmp_path, data))
    data["commands"]["BACKFLIP"] = dict(data["commands"]["MOVE_FORWARD"])
    with pytest.raises(ConfigError, match=r"commands\.BACKFLIP\.kind: .*high_level"):
        load_config(write(tmp_path, data))
    del data["commands"]["BACKFLIP"]
    data["commands"]["lie down"] = {"kind": "high_level", "duration_s": 1.0, "timeout_s": 2.0}
    with pytest.raises(ConfigError, match="'lie down' is not a command name"):
        load_config(write(tmp_path, data))


def test_a_command_cannot_be_missing(tmp_path, data):
    del data["commands"]["STOP"]
    with pytest.raises(ConfigError, match="STOP"):
        load_config(write(tmp_path, data))


def test_motion_needs_a_velocity(tmp_path, data):
    data["commands"]["TURN_LEFT"]["angular_z_radps"] = 0.0
    with pytest.raises(ConfigError, match=r"TURN_LEFT\.angular_z_radps: .*positive, not 0\.0"):
        load_config(write(tmp_path, data))


def test_not_json_and_missing(tmp_path):
    with pytest.raises(ConfigError, match="not valid JSON"):
        load_config(write(tmp_path, "{nope"))
    with pytest.raises(ConfigError, match="not found"):
        load_config(tmp_path / "absent.json")


def test_config_is_frozen():
    config = load_config()
    with pytest.raises(Exception):
        config.max_commands = 100


def test_json_schema_lists_exactly_the_allowed_commands():
    schema = load_config().json_schema()
    items = schema["properties"]["commands"]["items"]
    assert items["enum"] == [c.value for c in Command]
    assert all(c.builtin for c in Command) and len(list(Command)) == 8
    assert schema["properties"]["commands"]["maxItems"] == 8
    assert schema["required"] == ["commands"]
