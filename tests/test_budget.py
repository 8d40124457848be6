"""A per-request motion budget (issue 16.5): before anything runs, a plan's total travel and
rotation, computed from the config, must fit ``max_travel_m`` / ``max_rotation_rad``; tree files
obey ``max_commands`` like text; a config phrase that reads as a veto is a ConfigError."""

from __future__ import annotations

import json

import pytest

from pupper_bt import (ConfigError, KarelPupper, MockBackend, Plan, RuleParser, TreeFileError,
                       load_config)
from pupper_bt.commands import (CEILING_ROTATION_RAD, CEILING_TRAVEL_M, DEFAULT_CONFIG_PATH,
                                DEFAULT_MAX_ROTATION_RAD, DEFAULT_MAX_TRAVEL_M)
from pupper_bt.guard import SafetyGuard, admit
from pupper_bt.pipeline import Pipeline, Turn
from pupper_bt.treefile import load_tree
from tests.conftest import ROOT, run_cli


@pytest.fixture
def data():
    return json.loads(DEFAULT_CONFIG_PATH.read_text())


def write(tmp_path, data, name="commands_config.json"):
    path = tmp_path / name
    path.write_text(json.dumps(data))
    return path


def test_the_defaults_fit_every_plan_the_default_config_can_make():
    config = load_config()
    assert config.max_travel_m == DEFAULT_MAX_TRAVEL_M == 2.0
    assert config.max_rotation_rad == DEFAULT_MAX_ROTATION_RAD
    for name in ("MOVE_FORWARD", "MOVE_BACKWARD", "TURN_LEFT", "TURN_RIGHT", "WAVE"):
        assert config.plan_problem([name] * config.max_commands) is None, name


def test_a_plan_over_the_travel_budget_is_refused_before_it_runs(tmp_path, data):
    data["max_commands"] = 16
    config = load_config(write(tmp_path, data))
    plan = admit(Plan.of(["MOVE_FORWARD"] * 11), config=config)          # 11 x 0.2 m = 2.2 m
    assert plan.names == ["STOP"] and "travels 2.20 m" in plan.reason
    assert "max_travel_m=2" in plan.reason
    assert admit(Plan.of(["MOVE_FORWARD"] * 10), config=config).names == ["MOVE_FORWARD"] * 10
    turns = admit(Plan.of(["TURN_LEFT", "TURN_RIGHT"] * 8), config=config)  # 16 x 0.8 = 12.8 rad
    assert turns.names == ["STOP"] and "turns 12.80 rad" in turns.reason


def test_the_budget_is_computed_from_the_config_not_restated(tmp_path, data):
    data["commands"]["MOVE_FORWARD"]["duration_s"] = 2.0      # 0.4 m a step
    data["max_travel_m"] = 1.0
    config = load_config(write(tmp_path, data))
    assert config.plan_problem(["MOVE_FORWARD", "MOVE_FORWARD"]) is None
    assert "travels 1.20 m" in config.plan_problem(["MOVE_FORWARD"] * 3)


@pytest.mark.parametrize("field,value,match", [
    ("max_travel_m", CEILING_TRAVEL_M + 1, "ceiling"), ("max_travel_m", 0.0, "outside"),
    ("max_rotation_rad", CEILING_ROTATION_RAD + 1, "ceiling"), ("max_travel_m", True, "valid number"),
])
def test_the_budget_has_ceilings(tmp_path, data, field, value, match):
    data[field] = value
    with pytest.raises(ConfigError, match=match) as info:
        load_config(write(tmp_path, data))
    assert "\n" not in str(info.value) and field in str(info.value)


def test_a_command_that_alone_breaks_the_budget_is_a_config_error(tmp_path, data):
    data["max_travel_m"] = 0.1
    with pytest.raises(ConfigError, match="MOVE_FORWARD alone travels 0.20 m"):
        load_config(write(tmp_path, data))


def test_text_requests_are_held_to_the_budget(tmp_path, data, clock, lines):
    data["max_commands"] = 16
    config = load_config(write(tmp_path, data))
    robot = KarelPupper(backend=MockBackend(clock=clock, config=config, echo=lines.append),
                        clock=clock, config=config)
    pipeline = Pipeline(parser=RuleParser(config=config), robot=robot, history=False)
    turn = pipeline.say("walk forward twelve times")
    assert turn.plan.names == ["STOP"] and "max_travel_m" in turn.plan.reason
    assert lines == ["[MOCK PUPPER] stop"]


def test_a_turn_built_by_hand_is_admitted_again_before_it_runs(tmp_path, data, clock, lines):
    """The console's replays and any library caller build turns themselves: execute() checks."""
    data["max_commands"] = 16
    config = load_config(write(tmp_path, data))
    robot = KarelPupper(backend=MockBackend(clock=clock, config=config, echo=lines.append),
                        clock=clock, config=config)
    pipeline = Pipeline(parser=None, robot=robot, history=False)
    turn = pipeline.execute(Turn("replay", None, Plan.of(["MOVE_BACKWARD"] * 12)))
    assert turn.status == "REFUSED" and "travels 2.40 m" in turn.plan.reason
    assert lines == ["[MOCK PUPPER] stop"]


def test_tree_files_obey_max_commands_like_text(tmp_path):
    tree = tmp_path / "long.json"
    tree.write_text(json.dumps({"format": "pupper_bt.tree/1", "name": "long",
                                "steps": [{"repeat": 16, "steps": ["MOVE_FORWARD", "TURN_LEFT"]}]}))
    with pytest.raises(TreeFileError, match="longer than max_commands=8"):
        load_tree(tree)
    result = run_cli("--tree", str(tree), "--no-history")
    assert result.returncode == 2 and "[MOCK PUPPER]" not in result.stdout
    assert "max_commands=8" in result.stderr and result.stderr.count("\n") == 1


def test_a_tree_file_is_checked_against_the_config_given(tmp_path, data):
    data["max_commands"] = 4
    config = write(tmp_path, data)
    result = run_cli("--tree", "greeting", "--config", str(config), "--no-history")
    assert result.returncode == 0                               # 4 commands
    result = run_cli("--tree", "sit_stay", "--config", str(config), "--no-history")
    assert result.returncode == 2 and "max_commands=4" in result.stderr


def test_tree_files_obey_the_motion_budget(tmp_path, data):
    data["max_commands"] = 32
    config = write(tmp_path, data)
    tree = tmp_path / "far.json"
    tree.write_text(json.dumps({"format": "pupper_bt.tree/1", "name": "far",
                                "steps": [{"repeat": 12, "steps": ["MOVE_FORWARD"]}]}))
    result = run_cli("--tree", str(tree), "--config", str(config), "--no-history")
    assert result.returncode == 2 and "travels 2.40 m" in result.stderr
    assert "[MOCK PUPPER]" not in result.stdout


@pytest.mark.parametrize("phrase", ["run", "forever", "lie on the cat"])
def test_a_config_phrase_that_reads_as_a_veto_is_a_config_error(tmp_path, data, phrase):
    data["commands"]["LIE_DOWN"] = {"kind": "high_level", "duration_s": 1.0, "timeout_s": 3.0,
                                    "phrases": ["lie down", phrase]}
    path = write(tmp_path, data)
    config = load_config(path)                         # the file itself is well formed
    with pytest.raises(ConfigError, match=f"phrase '{phrase}' reads as a refused request"):
        SafetyGuard(config=config)
    result = run_cli("--text", "lie down", "--config", str(path), "--no-history")
    assert result.returncode == 2 and result.stderr.count("\n") == 1
    assert "LIE_DOWN" in result.stderr and "[MOCK PUPPER]" not in result.stdout


def test_a_harmless_config_phrase_is_fine(tmp_path, data):
    data["commands"]["LIE_DOWN"] = {"kind": "high_level", "duration_s": 1.0, "timeout_s": 3.0,
                                    "phrases": ["lie down", "take a nap"]}
    assert SafetyGuard(config=load_config(write(tmp_path, data)))


def test_the_packaged_trees_fit_the_packaged_config():
    for path in sorted((ROOT / "pupper_bt" / "trees").glob("*.json")):
        tree = load_tree(path)
        assert load_config().plan_problem(tree.commands()) is None, path.name


def test_the_labs_execute_commands_keeps_the_budget_too(tmp_path, data, clock, lines):
    from pupper_bt import execute_commands

    data["max_commands"] = 16
    config = load_config(write(tmp_path, data))
    robot = KarelPupper(backend=MockBackend(clock=clock, config=config, echo=lines.append),
                        clock=clock, config=config)
    report = execute_commands(robot, ["MOVE_FORWARD"] * 11)
    assert report.status == "FAILURE" and "travels 2.20 m" in report.reason
    assert lines == ["[MOCK PUPPER] stop"]
    assert execute_commands(robot, ["MOVE_FORWARD"] * 2).ok
