"""The pupper-v3 backend against the emulated robot, across processes over real DDS: one test per
fact of issue 17. pupper_bt runs as people run it (``python -m pupper_bt.run --backend pupper-v3``
with a terminal on stdin to answer the y/N); the emulator (tests/emulator_fixture.py) is the robot.

Everything is asserted on observed events (the emulator's lines and state, the run's record), with
deadlines generous enough for load 8 on 2 cores; the one timing claim (a killed run stops the
robot within 0.6 s) is measured on the emulator's own clock from the moment of the kill.
"""

from __future__ import annotations

import json
import os
import pty
import signal
import subprocess
import sys
import threading

import pytest

from pupper_bt.clock import MonotonicClock
from tests.conftest import ROOT, run_cli, subprocess_env
from tests.emulator_fixture import emulator, emulator_env  # noqa: F401

CLOCK = MonotonicClock()
LAB = ROOT / "llm_lab"
SIT_S = 394 / 40 + 1.0
OURS = "/llm_cmd_vel"


class Supervised:
    """``python -m pupper_bt.run --backend pupper-v3 --json ARGS`` (or a lab ``script``) with a
    terminal on stdin that answers ``answer`` to the y/N (typed ahead: the prompt reads it when it
    asks), stdout and stderr as pipes."""

    def __init__(self, *args: str, env: dict[str, str], answer: str = "y",
                 script: list[str] | None = None) -> None:
        master, slave = pty.openpty()
        self._master = master
        command = script or [sys.executable, "-m", "pupper_bt.run", "--backend", "pupper-v3",
                             "--json", "--no-history"]
        self.popen = subprocess.Popen([*command, *args], cwd=LAB if script else ROOT, env=env,
                                      stdin=slave, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                      text=True)
        os.close(slave)
        os.write(master, (answer + "\n").encode())
        self._out: list[str] = []
        self._err: list[str] = []
        self._readers = [threading.Thread(target=lambda s=stream, k=sink: k.extend(s), daemon=True)
                         for stream, sink in ((self.popen.stdout, self._out),
                                              (self.popen.stderr, self._err))]
        for reader in self._readers:
            reader.start()
        threading.Thread(target=self._drain_terminal, daemon=True).start()

    def _drain_terminal(self) -> None:  # the terminal's echo of what was typed
        try:
            while os.read(self._master, 1024):
                pass
        except OSError:
            pass

    def finish(self, timeout_s: float = 120.0) -> tuple[int, dict | None, str]:
        """Exit code, the --json record (None if there is none), stderr."""
        try:
            code = self.popen.wait(timeout=timeout_s)
        finally:
            if self.popen.poll() is None:
                self.popen.kill()
                self.popen.wait(timeout=10)
        for reader in self._readers:
            reader.join(timeout=10)
        os.close(self._master)
        out = "".join(self._out).strip()
        return code, json.loads(out.splitlines()[-1]) if out and self._json else None, self.stderr

    @property
    def _json(self) -> bool:
        return "--json" in self.popen.args

    @property
    def stdout(self) -> str:
        return "".join(self._out)

    @property
    def stderr(self) -> str:
        return "".join(self._err)


def walking_with_ours(state: dict) -> bool:
    return state.get("active_source") == OURS and state.get("linear_x_mps", 0.0) > 0.3


def test_stand_activates_the_controller_before_the_first_twist(emulator):
    run = emulator()
    cli = Supervised("--text", "stand up and walk forward", env=run.env)
    code, record, stderr = cli.finish()
    assert code == 0, stderr
    assert record["status"] == "SUCCESS" and record["commands"] == ["STAND", "MOVE_FORWARD"]
    assert "On the real robot: STAND, MOVE_FORWARD - travel 0.40 m" in stderr and "[y/N]" in stderr
    lines = run.emulator.lines()
    switch = next(i for i, l in enumerate(lines) if "switch_controller from service: "
                  "activate=['neural_controller']" in l and "strictness=STRICT -> ok=True" in l)
    walking = next(i for i, l in enumerate(lines) if "walking: follows the last /cmd_vel" in l)
    first_twist = next(i for i, l in enumerate(lines) if f"Input {OURS} activated" in l)
    assert switch < walking < first_twist  # activated, faded in, and only then our first Twist
    state = run.wait_state(lambda s: s.get("active_source") == "none")
    assert state["x_m"] > 0.2 and state["controllers"]["neural_controller"] == "active"


def test_a_sigkilled_run_stops_the_robot_through_the_mux_within_0_6_s(emulator):
    run = emulator()
    cli = Supervised("--text", "stand up and walk forward three times", env=run.env)
    run.wait_state(walking_with_ours, timeout_s=90)
    cli.popen.send_signal(signal.SIGKILL)
    killed_at = CLOCK.now()
    cli.finish()
    stopped = run.wait_state(lambda s: s.get("held_command") == [0.0, 0.0, 0.0]
                             and s.get("active_source") == "none", timeout_s=10)
    # The mux drops our input 0.5 s after its last message and sends the controller a zero Twist.
    assert stopped["last_cmd_vel"] == [0.0, 0.0, 0.0]
    latency_s = stopped["last_cmd_vel_s"] - killed_at
    print(f"zero Twist reached neural_controller {latency_s:.3f} s after the SIGKILL")
    assert latency_s <= 0.6, latency_s
    assert any(f"Input {OURS} timed out" in l for l in run.emulator.lines())


def test_sit_plays_its_animation_and_is_not_success_before_its_duration(emulator):
    run = emulator()
    cli = Supervised("--text", "sit down", env=run.env)
    code, record, stderr = cli.finish()
    assert code == 0, stderr
    sit = record["outcomes"][0]
    assert sit["command"] == "SIT" and sit["status"] == "SUCCESS"
    assert sit["elapsed_s"] >= SIT_S  # no completion signal: its frames at 40 fps plus the blend
    assert any("Starting animation 'stand_sit_stand_recording_2025-09-03_12-46-36_0'" in l
               for l in run.emulator.lines())
    assert record["pupper_v3"]["animations"] == ["stand_sit_stand_recording_2025-09-03_12-46-36_0"]


@pytest.mark.parametrize("takeover", ["estop", "joystick"])
def test_an_estop_or_a_joystick_takeover_mid_walk_ends_the_plan_failure(emulator, takeover):
    run = emulator()
    cli = Supervised("--text", "stand up and walk forward three times", env=run.env)
    run.wait_state(walking_with_ours, timeout_s=90)
    if takeover == "estop":
        run.estop_button()
    else:
        run.joystick(vx=0.5)
    code, record, stderr = cli.finish()
    assert code == 1, stderr
    assert record["status"] == "FAILURE"
    failed = [o for o in record["outcomes"] if o["status"] == "FAILURE"]
    assert [o["command"] for o in failed] == ["MOVE_FORWARD"]
    if takeover == "estop":
        assert "emergency stop on /emergency_stop" in failed[0]["reason"]
        assert run.wait_state(lambda s: s.get("estop") or
                              s["controllers"]["neural_controller"] != "active")
    else:
        assert "/teleop_cmd_vel" in failed[0]["reason"]
    assert [o["status"] for o in record["outcomes"]][-1] == "NOT_RUN"
    assert record["events"][-1] == "stop"


def test_speeds_below_the_floor_are_refused_at_load(tmp_path):
    data = json.loads((ROOT / "pupper_bt" / "commands_config.json").read_text())
    data["robots"]["pupper-v3"]["commands"]["MOVE_FORWARD"]["linear_x_mps"] = 0.2
    config = tmp_path / "commands_config.json"
    config.write_text(json.dumps(data))
    result = run_cli("--backend", "pupper-v3", "--config", config.name, "--dry-run", "--no-history",
                     "--text", "walk forward", cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        f"error: config file {config.name}: field robots.pupper-v3.commands.MOVE_FORWARD.linear_x_mps: "
        "|0.2| m/s is outside pupper-v3's band [0.4, 0.75] (too slow to move it)"]


def test_the_no_mux_layout_works_and_says_it_is_not_kill_safe(emulator, tmp_path):
    data = json.loads((ROOT / "pupper_bt" / "commands_config.json").read_text())
    data["robots"]["pupper-v3"]["layout"] = "no-mux"
    config = tmp_path / "commands_config.json"
    config.write_text(json.dumps(data))
    run = emulator("--no-mux", "--config", str(config))
    cli = Supervised("--config", str(config), "--text", "walk forward", env=run.env)
    code, record, stderr = cli.finish()
    assert code == 0, stderr
    assert "layout no-mux: Twist straight on /cmd_vel: NOT kill-safe" in stderr
    assert record["status"] == "SUCCESS" and record["pupper_v3"]["kill_safe"] is False
    state = run.wait_state(lambda s: s.get("held_command") == [0.0, 0.0, 0.0])
    assert state["x_m"] > 0.2  # walked, then held zero (the controller keeps the last Twist)


def test_a_real_run_needs_a_person_and_has_no_shortcut():
    result = run_cli("--backend", "pupper-v3", "--no-history", "--text", "stand up")
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        "error: the real robot runs only with a person at the terminal to confirm each plan "
        "(stdin is not a terminal): run it interactively"]
    result = run_cli("--backend", "pupper-v3", "--no-history", "--allow-unverified", "--text", "x")
    assert result.returncode == 2 and "--allow-unverified is not accepted on the real robot" in result.stderr
    result = run_cli("--backend", "pupper-v3", "--no-history", "--listen")
    assert result.returncode == 2 and "listening is not available on the real robot" in result.stderr
    lab = subprocess.run([sys.executable, "run_sim_llm_pipeline.py", "--mode", "real", "--parser",
                          "rules", "stand up"], cwd=LAB, capture_output=True, text=True, timeout=60,
                         stdin=subprocess.DEVNULL, env=subprocess_env())
    assert lab.returncode == 2 and "the real robot runs only with a person at the terminal" in lab.stderr


def test_no_robot_in_sight_is_one_line_before_anything_is_asked():
    cli = Supervised("--text", "stand up", env=emulator_env())
    code, record, stderr = cli.finish()
    assert code == 2 and "[y/N]" not in stderr and record["events"] == []
    assert record["error"].startswith("no Pupper v3 visible on ROS_DOMAIN_ID=")
    assert "/controller_manager/list_controllers did not appear within 5 s" in record["error"]


def test_the_labs_real_mode_drives_the_robot(emulator):
    run = emulator()
    env = dict(run.env, PUPPER_BT_HISTORY=str(ROOT / ".pytest_cache" / "lab-real-history.jsonl"))
    env.pop("PYTHONPATH", None)
    cli = Supervised("--mode", "real", "--parser", "rules", "stand up", env=env,
                     script=[sys.executable, "run_sim_llm_pipeline.py"])
    code, _, stderr = cli.finish()
    assert code == 0, stderr + cli.stdout
    assert "Validated commands: STAND" in cli.stdout and "On the real robot: STAND" in stderr
    assert run.wait_state(lambda s: s["controllers"]["neural_controller"] == "active")


def test_ctrl_c_mid_walk_sends_our_zero_before_the_mux_would(emulator):
    run = emulator()
    cli = Supervised("--text", "stand up and walk forward three times", env=run.env)
    run.wait_state(walking_with_ours, timeout_s=90)
    cli.popen.send_signal(signal.SIGINT)
    # Our zero Twist arrives while our input still owns the mux: pupper_bt stopped the robot
    # itself, it did not leave it to the mux's 0.5 s timeout.
    stopped = run.wait_state(lambda s: s.get("held_command") == [0.0, 0.0, 0.0], timeout_s=10)
    assert stopped["active_source"] == OURS
    code, record, _ = cli.finish()
    assert code == 130 and record["status"] == "PREEMPTED"


def test_the_hard_stop_a_person_asks_for_is_the_robots_emergency_stop(emulator):
    run = emulator()
    assert run.switch(activate=["neural_controller"])["ok"]
    run.wait_state(lambda s: s.get("legs") == "walking", timeout_s=30)
    result = run_cli("--backend", "pupper-v3", "--emergency-stop", "--no-history", env=run.env)
    assert result.returncode == 0, result.stderr
    assert "emergency stop sent on /emergency_stop" in result.stderr
    assert run.wait_state(lambda s: s.get("estop") is True, timeout_s=20)
