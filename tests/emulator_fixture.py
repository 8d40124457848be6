"""Start an emulated Pupper v3 for a test, and be the people around it.

``emulator`` (a pytest fixture; import it into a test module with
``from tests.emulator_fixture import emulator  # noqa: F401``) gives a starter:

    run = emulator()                       # python -m pupper_bt.emulator, stock (mux) layout
    run = emulator("--no-mux")             # the course's lab layout
    run.env                                # environment for other processes (same ROS domain)
    run.joystick(vx=0.5)                   # a person holds the stick (50 Hz on /teleop_cmd_vel,
    run.joystick_release()                 #   /cmd_vel in --no-mux); release = centred (zeros)
    run.joystick_off()                     # the joystick stops publishing altogether
    run.stream("/llm_cmd_vel", vx=0.4)     # another program's input at 20 Hz; stop_stream(topic)
    run.estop_button()                     # the joystick's e-stop (joy_util_node: /emergency_stop
    run.release_button()                   #   + deactivate all); its start button re-activates
    run.emergency_stop()                   # only std_msgs/Empty on /emergency_stop
    run.animation("stand_sit_stand_recording_2025-09-03_12-46-36_0")
    run.switch(activate=[...], deactivate=[...], strictness="STRICT") -> {"ok", "message"}
    run.list_controllers() -> {name: state}
    run.state() -> the latest /pupper_emulator/state; run.wait_state(pred, timeout_s) -> state
    run.wire("cmd_vel" | "active_source") -> what the driver heard, [{"t", ...}]
    run.imu_count() -> IMU messages heard so far
    run.emulator.wait_line(pred) / run.emulator.lines() -> the emulator's printed lines
    run.kill()                             # SIGKILL the emulator (the robot "vanishes")

Every run gets its own ROS_DOMAIN_ID (121..220, apart from test_ros2_integration's 1..100) with
localhost-only discovery; the fixture ends every process it started.
"""

from __future__ import annotations

import itertools
import json
import queue
import random
import signal
import subprocess
import sys
import threading
from typing import Callable

import pytest

from pupper_bt.clock import MonotonicClock

from tests.conftest import ROOT, subprocess_env

CLOCK = MonotonicClock()
PYTHON = sys.executable
STRICTNESS = {"BEST_EFFORT": 1, "STRICT": 2, "AUTO": 3, "FORCE_AUTO": 4, "DEFAULT": 0}
# Generous: at load 8 on 2 cores a Python ROS process takes 10-20 s to import and discover.
START_TIMEOUT_S = 60.0
_DOMAIN_BASE = random.randrange(100)
_domains = itertools.count()


def emulator_env() -> dict[str, str]:
    domain = 121 + (_DOMAIN_BASE + next(_domains)) % 100
    return subprocess_env(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
                          PYTHONUNBUFFERED="1")


class Proc:
    """A subprocess whose stdout lines are collected (with receive times) by a reader thread."""

    def __init__(self, args: list[str], env: dict[str, str], *, stdin: bool = False) -> None:
        self.args = args
        self.popen = subprocess.Popen(
            args, cwd=ROOT, env=env, stdin=subprocess.PIPE if stdin else subprocess.DEVNULL,
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self._queue: "queue.Queue[tuple[float, str]]" = queue.Queue()
        self.seen: list[tuple[float, str]] = []
        self._stderr: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        threading.Thread(target=lambda: self._stderr.extend(self.popen.stderr), daemon=True).start()

    def _read(self) -> None:
        for line in self.popen.stdout:
            self._queue.put((CLOCK.now(), line.rstrip("\n")))

    @property
    def stderr(self) -> str:
        return "".join(self._stderr)

    def drain(self) -> list[tuple[float, str]]:
        while True:
            try:
                self.seen.append(self._queue.get_nowait())
            except queue.Empty:
                return self.seen

    def lines(self) -> list[str]:
        return [line for _, line in self.drain()]

    def wait_line(self, predicate: Callable[[str], bool], timeout_s: float = 30.0,
                  *, since: int | None = None) -> tuple[float, str]:
        """The first line (from index ``since`` of everything seen, default: new lines only)."""
        start = len(self.drain()) if since is None else since
        for item in self.seen[start:]:
            if predicate(item[1]):
                return item
        deadline = CLOCK.now() + timeout_s
        while True:
            remaining = deadline - CLOCK.now()
            if remaining <= 0:
                raise AssertionError(f"{self.args[1:3]}: no matching line within {timeout_s} s; "
                                     f"stderr:\n{self.stderr[-3000:]}")
            try:
                item = self._queue.get(timeout=min(remaining, 0.5))
            except queue.Empty:
                if self.popen.poll() is not None and self._queue.empty():
                    raise AssertionError(f"{self.args[1:3]} exited ({self.popen.returncode}):\n"
                                         f"{self.stderr[-3000:]}")
                continue
            self.seen.append(item)
            if predicate(item[1]):
                return item

    def end(self) -> None:
        if self.popen.poll() is None:
            self.popen.send_signal(signal.SIGINT)
            try:
                self.popen.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.popen.kill()
                self.popen.wait(timeout=10)


class EmulatorRun:
    """One emulator and its driver (the joystick, the wire witness, a service client)."""

    def __init__(self, *args: str, env: dict[str, str] | None = None) -> None:
        self.env = env or emulator_env()
        self.no_mux = "--no-mux" in args
        self.emulator = Proc([PYTHON, "-m", "pupper_bt.emulator", *args], self.env)
        joystick_topic = "/cmd_vel" if self.no_mux else "/teleop_cmd_vel"
        self.driver = Proc([PYTHON, str(ROOT / "tests" / "emulator_driver.py"),
                            "--joystick-topic", joystick_topic], self.env, stdin=True)
        self._ids = itertools.count(1)

    def wait_ready(self, timeout_s: float = START_TIMEOUT_S) -> "EmulatorRun":
        """Until the emulator printed its start and the driver hears its state and services."""
        self.emulator.wait_line(lambda l: l.startswith("Pupper v3 emulator started"),
                                timeout_s, since=0)
        self.driver.wait_line(lambda l: '"ready"' in l, timeout_s, since=0)
        return self

    # -- inputs -----------------------------------------------------------------------------
    def _send(self, **cmd) -> None:
        self.driver.popen.stdin.write(json.dumps(cmd) + "\n")
        self.driver.popen.stdin.flush()

    def joystick(self, *, vx: float = 0.0, vy: float = 0.0, yaw: float = 0.0) -> None:
        self._send(op="joystick", vx=vx, vy=vy, yaw=yaw)

    def joystick_release(self) -> None:
        self.joystick()

    def joystick_off(self) -> None:
        self._send(op="joystick_off")

    def stream(self, topic: str, *, vx: float = 0.0, vy: float = 0.0, yaw: float = 0.0,
               rate_hz: float = 20.0) -> None:
        self._send(op="stream", topic=topic, vx=vx, vy=vy, yaw=yaw, rate_hz=rate_hz)

    def stop_stream(self, topic: str) -> None:
        self._send(op="stop_stream", topic=topic)

    def estop_button(self) -> None:
        self._send(op="buttons", buttons=[1 if i == 12 else 0 for i in range(13)])

    def release_button(self) -> None:
        self._send(op="buttons", buttons=[1 if i == 9 else 0 for i in range(13)])

    def emergency_stop(self) -> None:
        self._send(op="emergency_stop")

    def animation(self, name: str) -> None:
        self._send(op="animation", name=name)

    def _call(self, timeout_s: float, **cmd) -> dict:
        ident = next(self._ids)
        start = len(self.driver.drain())
        self._send(id=ident, **cmd)
        _, line = self.driver.wait_line(lambda l: l.startswith(f'{{"reply": {ident},'), timeout_s,
                                        since=start)
        answer = json.loads(line)
        assert "error" not in answer, answer
        return answer

    def switch(self, *, activate: list[str] = (), deactivate: list[str] = (),
               strictness: str = "STRICT", timeout_s: float = 15.0) -> dict:
        return self._call(timeout_s, op="switch", activate=list(activate),
                          deactivate=list(deactivate), strictness=STRICTNESS[strictness])

    def list_controllers(self, *, timeout_s: float = 15.0) -> dict[str, str]:
        answer = self._call(timeout_s, op="list")
        return {c["name"]: c["state"] for c in answer["controllers"]}

    # -- observation ------------------------------------------------------------------------
    def _messages(self, topic: str) -> list[dict]:
        out = []
        for _, line in self.driver.drain():
            if line.startswith('{"topic": "' + topic + '"'):
                out.append(json.loads(line))
        return out

    def state(self) -> dict:
        states = self._messages("state")
        return states[-1]["state"] if states else {}

    def wait_state(self, predicate: Callable[[dict], bool], timeout_s: float = 20.0) -> dict:
        """The first state published from now on for which ``predicate`` holds."""
        def match(line: str) -> bool:
            return line.startswith('{"topic": "state"') and predicate(json.loads(line)["state"])
        _, line = self.driver.wait_line(match, timeout_s)
        return json.loads(line)["state"]

    def wire(self, topic: str) -> list[dict]:
        return self._messages(topic)

    def imu_count(self) -> int:
        counts = self._messages("imu")
        return counts[-1]["count"] if counts else 0

    def kill(self) -> None:
        self.emulator.popen.kill()
        self.emulator.popen.wait(timeout=10)

    def end(self) -> None:
        for proc in (self.driver, self.emulator):
            proc.end()


@pytest.fixture
def emulator():
    """A starter: ``emulator(*args)`` runs ``python -m pupper_bt.emulator ARGS`` and a driver."""
    pytest.importorskip("rclpy")
    try:
        from pupper_bt.ros2.interfaces import controller_manager_srv

        controller_manager_srv()
    except Exception as exc:  # not built: setup.sh all builds it
        pytest.skip(f"controller_manager_msgs unavailable: {exc}")
    runs: list[EmulatorRun] = []

    def start(*args: str, env: dict[str, str] | None = None) -> EmulatorRun:
        run = EmulatorRun(*args, env=env)
        runs.append(run)  # ended even if it never becomes ready
        return run.wait_ready()

    yield start
    for run in reversed(runs):
        run.end()
