"""The config is the allow-list and the one source of the command set (issue 11, item 6).

Removing WAVE from commands_config.json disables it everywhere; adding a LIE_DOWN posture needs no
code, only the config (and its phrases). Checked through the library, the CLI (--config) and the
lab's scripts run as a student runs them (a copy of llm_lab/ with an edited config).
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import pytest

from pupper_bt import (Command, ConfigError, KarelPupper, MockParser, Plan, answer_items,
                       load_config, load_prompt, make_parser, render_prompt, sanitize_commands)
from pupper_bt.commands import DEFAULT_CONFIG_PATH
from tests.conftest import ROOT, run_cli, subprocess_env

LIE_DOWN = {"kind": "high_level", "duration_s": 1.5, "timeout_s": 3.0,
            "description": "lie down flat", "phrases": ["lie down", "get down"]}


def variant(tmp_path, *, drop=(), add=None, name="commands_config.json"):
    data = json.loads(DEFAULT_CONFIG_PATH.read_text())
    for command in drop:
        del data["commands"][command]
    data["commands"].update(add or {})
    path = tmp_path / name
    path.write_text(json.dumps(data))
    return path


@pytest.fixture
def no_wave(tmp_path):
    return load_config(variant(tmp_path, drop=["WAVE"], name="no_wave.json"))


@pytest.fixture
def lie_down(tmp_path):
    return load_config(variant(tmp_path, add={"LIE_DOWN": LIE_DOWN}, name="lie_down.json"))


# -- library --------------------------------------------------------------------------------------
def test_sanitize_refuses_a_disabled_command_and_says_so(no_wave):
    plan = sanitize_commands("TURN_LEFT\nWAVE", config=no_wave)
    assert plan.names == ["STOP"] and plan.reason == "WAVE is disabled in commands_config.json"
    assert sanitize_commands('{"commands": ["wave"]}', config=no_wave).reason == (
        "WAVE is disabled in commands_config.json")
    both = sanitize_commands("WAVE, JUMP", config=no_wave)
    assert both.reason == "WAVE is disabled in commands_config.json; not an allowed command: 'JUMP'"
    # the old signature still works, against the packaged config
    assert sanitize_commands(["TURN_LEFT", "WAVE"], max_commands=8).names == ["TURN_LEFT", "WAVE"]
    assert sanitize_commands(["SIT"] * 3, max_commands=2).refused


def test_sanitize_uses_the_configs_max_commands(tmp_path):
    data = json.loads(DEFAULT_CONFIG_PATH.read_text())
    data["max_commands"] = 2
    (tmp_path / "c.json").write_text(json.dumps(data))
    config = load_config(tmp_path / "c.json")
    assert "max_commands=2" in sanitize_commands("SIT\nSTAND\nSIT", config=config).reason
    assert sanitize_commands("SIT\nSTAND", config=config).names == ["SIT", "STAND"]


def test_an_added_command_is_allowed_only_by_its_config(lie_down):
    assert sanitize_commands("STAND\nLIE_DOWN", config=lie_down).names == ["STAND", "LIE_DOWN"]
    assert sanitize_commands("LIE_DOWN").reason == "not an allowed command: 'LIE_DOWN'"
    assert lie_down.allowed[-1] == "LIE_DOWN" and lie_down.spec("LIE_DOWN").high_level == "LIE_DOWN"
    with pytest.raises(ValueError, match="LIE_DOWN is not a command in commands_config.json"):
        Plan.of(["LIE_DOWN"], config=load_config())


def test_the_schema_and_the_prompt_follow_the_config(no_wave, lie_down):
    assert "WAVE" not in no_wave.json_schema()["properties"]["commands"]["items"]["enum"]
    assert lie_down.json_schema()["properties"]["commands"]["items"]["enum"][-1] == "LIE_DOWN"
    prompt = render_prompt(load_prompt(), no_wave)
    assert "WAVE" not in prompt and "Can you say hello?" not in prompt
    assert "TURN_LEFT\nSIT" in prompt                        # other examples are kept
    prompt = render_prompt(load_prompt(), lie_down)
    assert "\nSTOP\nLIE_DOWN\n" in prompt and '"lie down" or "get down" is LIE_DOWN' in prompt
    for name in ("ollama", "openai"):
        parser = make_parser(name, config=no_wave, url="http://127.0.0.1:9")
        body = parser.request_body("hi")
        schema = body.get("format") or body["response_format"]["json_schema"]["schema"]
        assert "WAVE" not in schema["properties"]["commands"]["items"]["enum"]
        assert "WAVE" not in json.dumps(body)


def test_the_mock_parser_follows_the_config(no_wave, lie_down):
    assert MockParser(config=no_wave).respond("say hello") == "STOP"
    assert MockParser().respond("say hello") == "WAVE"
    assert MockParser(config=lie_down).respond("stand up, then get down") == "STAND\nLIE_DOWN"
    assert make_parser("mock", config=lie_down).respond("please lie  down") == "LIE_DOWN"


def test_the_rule_parsers_wave_is_refused_at_the_gate(no_wave):
    from pupper_bt import Pipeline

    robot = KarelPupper("mock", config=no_wave, echo=None)
    turn = Pipeline(parser=make_parser("rules", config=no_wave), robot=robot, history=False).say("wave")
    assert turn.plan.names == ["STOP"] and "WAVE is disabled" in turn.plan.reason
    assert "wave" not in turn.report.events


def test_an_added_posture_runs_on_the_mock_robot(lie_down):
    lines = []
    robot = KarelPupper("mock", config=lie_down, echo=lines.append)
    assert robot.run(["LIE_DOWN"]).ok
    assert lines == ["[MOCK PUPPER] lie down"]
    with pytest.raises(ConfigError, match="WAVE is disabled"):
        KarelPupper("mock", config=load_config(variant_path_no_wave()), echo=None).run(["WAVE"])


def variant_path_no_wave():
    import tempfile
    from pathlib import Path

    return variant(Path(tempfile.mkdtemp()), drop=["WAVE"])


def test_answer_items_is_the_handouts_one_per_line():
    assert answer_items('{"commands": ["TURN_LEFT", "SIT"]}') == ["TURN_LEFT", "SIT"]
    assert answer_items("```\nTURN_LEFT\nSIT\n```") == ["TURN_LEFT", "SIT"]
    assert answer_items('{"commands": ["SIT", {"x": 1}]}') == ["SIT", '{"x": 1}']  # still refused later
    assert answer_items("") == [] and answer_items(None) == []


# -- the CLI ----------------------------------------------------------------------------------------
def test_cli_with_a_config_without_wave(tmp_path):
    path = variant(tmp_path, drop=["WAVE"])
    result = run_cli("--config", str(path), "--parser", "mock", "--text", "wave hello", "--json",
                     "--backend", "mock", "--no-history")
    record = json.loads(result.stdout)
    assert record["commands"] == ["STOP"] and "wave" not in record["events"]
    result = run_cli("--config", str(path), "--parser", "rules", "--text", "wave", "--json",
                     "--backend", "mock", "--no-history")
    record = json.loads(result.stdout)
    assert record["commands"] == ["STOP"] and "WAVE is disabled in commands_config.json" in record["reason"]


def test_cli_with_a_config_adding_lie_down(tmp_path):
    path = variant(tmp_path, add={"LIE_DOWN": LIE_DOWN})
    result = run_cli("--config", str(path), "--parser", "mock", "--text", "stand up and lie down",
                     "--json", "--backend", "mock", "--no-history")
    assert result.returncode == 0, result.stderr
    record = json.loads(result.stdout)
    assert record["commands"] == ["STAND", "LIE_DOWN"] and record["events"] == ["stand", "lie down"]


# -- the lab's scripts ------------------------------------------------------------------------------
def lab_copy(tmp_path, **change):
    copy = tmp_path / "llm_lab"
    shutil.copytree(ROOT / "llm_lab", copy, ignore=shutil.ignore_patterns("outputs", "__pycache__", ".venv"))
    (copy / "_pupper_path.py").write_text((copy / "_pupper_path.py").read_text().replace(
        "_ROOT = Path(__file__).resolve().parent.parent", f"_ROOT = Path({str(ROOT)!r})"))
    variant(copy, **change)
    return copy


def run_lab(copy, script, *args):
    env = subprocess_env()
    env.pop("PYTHONPATH")
    return subprocess.run([sys.executable, script, *args], cwd=copy, env=env, capture_output=True,
                          text=True, timeout=60, stdin=subprocess.DEVNULL)


def test_lab_scripts_with_wave_removed(tmp_path):
    copy = lab_copy(tmp_path, drop=["WAVE"])
    result = run_lab(copy, "run_mock_pipeline.py", "Can you say hello?", "Turn left and sit")
    assert result.returncode == 0, result.stderr
    assert "[MOCK PUPPER] wave" not in result.stdout and "Traceback" not in result.stderr
    assert "[MOCK PUPPER] turn left" in result.stdout
    result = run_lab(copy, "ros2_pupper_bridge.py", "WAVE")  # refused before ROS 2 is needed
    assert "Validated commands: STOP  (refused: WAVE is disabled in commands_config.json)" in result.stdout
    code = "from command_parser import sanitize_commands as s; print(s(['WAVE']).reason)"
    result = subprocess.run([sys.executable, "-c", code], cwd=copy, capture_output=True, text=True,
                            timeout=60, env={k: v for k, v in subprocess_env().items() if k != "PYTHONPATH"})
    assert result.stdout.strip() == "WAVE is disabled in commands_config.json", result.stderr
    # run_karel_test calls robot.wave(): the disabled command fails in one line, nothing moves after
    result = run_lab(copy, "run_karel_test.py")
    assert "[MOCK PUPPER] wave" not in result.stdout and "Traceback" not in result.stderr
    assert result.returncode == 2 and "WAVE is disabled" in result.stderr


def test_lab_scripts_with_lie_down_added(tmp_path):
    copy = lab_copy(tmp_path, add={"LIE_DOWN": LIE_DOWN})
    result = run_lab(copy, "run_mock_pipeline.py", "Stand up and lie down.")
    assert result.returncode == 0, result.stderr
    assert "Mock parser output: STAND, LIE_DOWN" in result.stdout
    assert "Validated commands: STAND, LIE_DOWN" in result.stdout
    assert "[MOCK PUPPER] lie down" in result.stdout
    code = "from karel_pupper import KarelPupper; r = KarelPupper(); print(r.lie_down().ok); r.jump()"
    result = subprocess.run([sys.executable, "-c", code], cwd=copy, capture_output=True, text=True,
                            timeout=60, env={k: v for k, v in subprocess_env().items() if k != "PYTHONPATH"})
    assert result.stdout.splitlines() == ["[MOCK PUPPER] lie down", "True"]
    assert "AttributeError: KarelPupper has no method 'jump'" in result.stderr


def test_lab_script_with_a_config_out_of_bounds_is_one_line(tmp_path):
    copy = lab_copy(tmp_path)
    data = json.loads((copy / "commands_config.json").read_text())
    data["commands"]["MOVE_FORWARD"]["linear_x_mps"] = -0.2
    (copy / "commands_config.json").write_text(json.dumps(data))
    result = run_lab(copy, "run_mock_pipeline.py", "move forward")
    assert result.returncode == 2 and "[MOCK PUPPER]" not in result.stdout
    assert result.stderr.count("\n") == 1 and "MOVE_FORWARD.linear_x_mps" in result.stderr


def test_the_rule_parser_reads_a_config_commands_phrases(lie_down):
    from pupper_bt import RuleParser

    parser = RuleParser(config=lie_down)
    result = parser.parse("please stand up, then lie down")
    assert result.names == ["STAND", "LIE_DOWN"] and result.verified
    assert parser.parse("get down twice").names == ["LIE_DOWN", "LIE_DOWN"]
    assert RuleParser().parse("lie down").names == ["STOP"]      # the packaged config has none
