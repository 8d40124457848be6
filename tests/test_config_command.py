"""A command added in a config, and nowhere in code, works through every layer (issue 19.1).

The config here is the packaged one plus LIE_DOWN: a held posture that blocks motion, with its
own phrase. Nothing else changes: the same code runs it on the mock backend, the in-process
simulator, the ROS 2 simulator in its own process (``python -m pupper_bt.sim --config``, driven
by ``python -m pupper_bt.run --backend ros2``), the web console, and the lab's KarelPupper. Each
simulator's SUCCESS is shown to come from modelling the command: the same plan on a simulator
whose config lacks LIE_DOWN is FAILURE and counted as unknown.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from pupper_bt import FakeClock, KarelPupper, RuleParser, SimBackend, load_config
from pupper_bt.commands import DEFAULT_CONFIG_PATH
from pupper_bt.kinematics import IGNORED_MESSAGE, Posture

from tests.conftest import ROOT, subprocess_env

LIE_DOWN = {"kind": "high_level", "high_level": "LIE_DOWN", "duration_s": 1.0, "timeout_s": 3.0,
            "posture": "held", "blocks_motion": True, "state_word": "lying down",
            "description": "lie down flat", "phrases": ["lie down"]}


def write_config(folder: Path) -> Path:
    data = json.loads(DEFAULT_CONFIG_PATH.read_text(encoding="utf-8"))
    data["commands"]["LIE_DOWN"] = LIE_DOWN
    path = folder / "commands_config.json"
    path.write_text(json.dumps(data, indent=2), encoding="utf-8")
    return path


@pytest.fixture
def config_path(tmp_path) -> Path:
    return write_config(tmp_path)


# -- mock ---------------------------------------------------------------------------------------
def test_the_mock_robot_has_a_method_and_a_name_for_it(config_path):
    lines: list[str] = []
    config = load_config(config_path)
    robot = KarelPupper(mode="mock", config=config, echo=lines.append)
    assert robot.lie_down().status == "SUCCESS"
    assert robot.do("LIE_DOWN").ok and robot.do("lie down").ok
    assert lines == ["[MOCK PUPPER] lie down"] * 3
    # The rule parser reads its phrase from the same config: "lie down" is the plan.
    assert RuleParser(config=config).parse("please lie down").commands == ("LIE_DOWN",)
    # Without the config it is no command at all: no method, and nothing runs by name.
    plain = KarelPupper(mode="mock", echo=lines.append)
    with pytest.raises(AttributeError, match="no method 'lie_down'"):
        plain.lie_down()
    assert len(lines) == 3


# -- the in-process simulator ------------------------------------------------------------------
def test_the_sim_models_the_posture_and_blocks_motion_while_in_it(config_path):
    config = load_config(config_path)
    clock, said = FakeClock(), []
    sim = SimBackend(clock=clock, config=config, echo=said.append)
    robot = KarelPupper(mode="mock", config=config, clock=clock, backend=sim)
    assert robot.lie_down().status == "SUCCESS"
    pose = sim.pose
    assert (pose.state, pose.posture, pose.blocked) == ("LIE_DOWN", Posture("LIE_DOWN"), "lying down")
    assert robot.move_forward().ok and sim.pose.x_m == 0.0     # lying down: the robot stays put
    assert IGNORED_MESSAGE.format(reason="lying down", label="MOVE_FORWARD") in said
    assert said[-1].endswith("state=LIE_DOWN")
    assert sim.model.counts()["high_level_counts"] == {"LIE_DOWN": 1}
    robot.stand()
    assert robot.move_forward().ok and sim.pose.x_m == pytest.approx(0.2)


def test_the_sims_success_comes_from_modelling_it(config_path):
    # The robot's config has LIE_DOWN; the simulator's (the packaged one) does not: FAILURE.
    clock = FakeClock()
    sim = SimBackend(clock=clock, config=load_config())
    robot = KarelPupper(mode="mock", config=load_config(config_path), clock=clock, backend=sim)
    report = robot.lie_down()
    assert report.status == "FAILURE" and "the simulator has no LIE_DOWN" in report.reason
    assert sim.model.counts()["unknown_high_level"] == 1 and sim.pose.state != "LIE_DOWN"


# -- the ROS 2 simulator, a separate process -----------------------------------------------------
def test_the_ros2_simulator_models_it_from_its_config(tmp_path, config_path):
    pytest.importorskip("rclpy")
    from tests.test_ros2_integration import Proc, Sim, finish, ros_env

    env, started = ros_env(), []

    def start(proc):
        started.append(proc)
        return proc

    def cli(text: str) -> Proc:
        return start(Proc([sys.executable, "-m", "pupper_bt.run", "--backend", "ros2", "--parser",
                           "rules", "--no-history", "--config", str(config_path), "--text", text,
                           "--json"], env))

    try:
        # First a simulator on the packaged config: it does not know LIE_DOWN, and says so.
        plain = start(Sim([sys.executable, "-m", "pupper_bt.sim", "--rate", "50"], env))
        plain.wait_line(lambda l: l.startswith("Pupper ROS2 simulator started."))
        code, result, _ = finish(cli("lie down"), timeout_s=60)
        assert code != 0 and result["status"] == "FAILURE", result
        assert "the simulator ignored LIE_DOWN" in result["reason"], result
        plain.wait_line(lambda l: l.startswith("ignored unknown high-level command 'LIE_DOWN'"))
        plain.end()
        # Then one given the config: the same plan is modelled, and motion is blocked.
        sim = start(Sim([sys.executable, "-m", "pupper_bt.sim", "--rate", "50", "--config",
                         str(config_path)], env))
        sim.wait_line(lambda l: l.startswith("Pupper ROS2 simulator started."))
        code, result, _ = finish(cli("lie down, then walk forward"), timeout_s=60)
        assert code == 0 and result["commands"] == ["LIE_DOWN", "MOVE_FORWARD"], result
        sim.wait_line(lambda l: l == "pose x=0.00, y=0.00, theta=0.00, state=LIE_DOWN")
        sim.wait_line(lambda l: l == IGNORED_MESSAGE.format(reason="lying down", label="MOVE_FORWARD"))
    finally:
        for proc in reversed(started):
            proc.end()


# -- the web console -----------------------------------------------------------------------------
def test_the_console_plans_runs_and_draws_it(config_path):
    pytest.importorskip("fastapi", reason="pip install 'pupper_bt[console]'")
    from fastapi.testclient import TestClient

    from pupper_bt.console import ConsoleSession, LockedBackend
    from pupper_bt.console.app import create_app
    from pupper_bt.pipeline import Pipeline

    config = load_config(config_path)
    clock = FakeClock()
    backend = LockedBackend(SimBackend(clock=clock, config=config))
    robot = KarelPupper(backend=backend, clock=clock, config=config)
    session = ConsoleSession(pipeline=Pipeline(parser=RuleParser(config=config), robot=robot,
                                               history=False), clock=clock)
    session.open()
    local = "http://127.0.0.1:8080"
    with TestClient(create_app(session), base_url=local) as client:
        with client.websocket_connect(local.replace("http", "ws") + "/ws") as page:
            hello = page.receive_json()
            page.send_text('{"type": "take"}')
            headers = {"X-Console-Client": hello["client"]}
            frame = _until(page, lambda f: f["you_control"])
            planned = client.post("/api/plan", json={"text": "lie down"}, headers=headers)
            assert planned.status_code == 200, planned.text
            plan = planned.json()["plan"]
            assert plan["commands"] == ["LIE_DOWN"] and plan["runnable"], plan
            assert client.post("/api/run", json={"turn_id": plan["turn_id"]}, headers=headers).status_code == 200
            session._worker.join(timeout=60)
            assert session.snapshot()["status"] == "SUCCESS", session.snapshot()
            frame = _until(page, lambda f: f["pose"] and f["pose"]["state"] == "LIE_DOWN")
    # Drawn in the config's colour for it (none given: derived from the name), as RViz draws it.
    assert frame["pose"]["colour"] == config.colour("LIE_DOWN") != config.colour("SIT")
    session.close()


def _until(ws, predicate) -> dict:
    for _ in range(400):
        message = ws.receive_json()
        if message["type"] == "frame" and predicate(message):
            return message
    raise AssertionError("the live view never showed it")


# -- the lab ---------------------------------------------------------------------------------------
def test_the_lab_robot_gets_it_from_the_lab_folders_config(tmp_path):
    copy = tmp_path / "llm_lab"
    shutil.copytree(ROOT / "llm_lab", copy, ignore=shutil.ignore_patterns("outputs", "__pycache__"))
    (copy / "_pupper_path.py").write_text((ROOT / "llm_lab" / "_pupper_path.py").read_text().replace(
        "_ROOT = Path(__file__).resolve().parent.parent", f"_ROOT = Path({str(ROOT)!r})"))
    write_config(copy)  # the student's edit: one entry in llm_lab/commands_config.json
    code = ("from karel_pupper import KarelPupper\n"
            "robot = KarelPupper(mode='mock')\n"
            "print(robot.lie_down().status, robot.do('LIE_DOWN').status)\n")
    env = subprocess_env()
    env.pop("PYTHONPATH", None)
    result = subprocess.run([sys.executable, "-c", code], cwd=copy, env=env, capture_output=True,
                            text=True, timeout=60, stdin=subprocess.DEVNULL)
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == ["[MOCK PUPPER] lie down", "[MOCK PUPPER] lie down",
                                          "SUCCESS SUCCESS"]


def test_colours_come_from_the_config_or_the_name():
    config = load_config()
    assert config.colour("SIT") == "#1a66ff" and config.colour("STOP") == "#e61a1a"
    derived = config.colour("LIE_DOWN")
    assert derived == load_config().colour("LIE_DOWN") and len(derived) == 7   # the same every run
    assert config.colour("LIE_DOWN") != config.colour("ROLL_OVER")


@pytest.mark.parametrize("field, value, says", [
    ("blocks_motion", True, "only a high-level command has a posture: remove blocks_motion"),
    ("posture", "gesture", "only a high-level command has a posture: remove posture"),
])
def test_posture_fields_belong_to_high_level_commands_only(tmp_path, field, value, says):
    from pupper_bt import ConfigError

    data = json.loads(DEFAULT_CONFIG_PATH.read_text(encoding="utf-8"))
    data["commands"]["MOVE_FORWARD"][field] = value
    (tmp_path / "bad.json").write_text(json.dumps(data), encoding="utf-8")
    with pytest.raises(ConfigError, match=says):
        load_config(tmp_path / "bad.json")


def test_a_config_gesture_is_timed_then_the_robot_stands_again(tmp_path):
    data = json.loads(DEFAULT_CONFIG_PATH.read_text(encoding="utf-8"))
    data["commands"]["BOW"] = {"kind": "high_level", "duration_s": 1.5, "timeout_s": 3.0,
                               "posture": "gesture", "phrases": ["take a bow"]}
    (tmp_path / "bow.json").write_text(json.dumps(data), encoding="utf-8")
    clock = FakeClock()
    sim = SimBackend(clock=clock, config=load_config(tmp_path / "bow.json"))
    robot = KarelPupper(mode="mock", config=sim.config, clock=clock, backend=sim)
    robot.sit()
    assert robot.bow().ok and sim.pose.state == "STAND" and sim.pose.blocked is None
    (bow,) = [s for s in sim.segments() if s.label == "BOW"]
    assert bow.duration_s == pytest.approx(1.5)
