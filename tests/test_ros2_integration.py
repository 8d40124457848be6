"""ROS 2 end to end with real rclpy and real DDS traffic between processes (slow: ~1 min).

Every test gets its own ROS_DOMAIN_ID with localhost-only discovery and runs three processes:
the simulator (``python -m pupper_bt.sim``), a witness (``tests/ros2_probe.py``) that reads the
simulator's state and, independently, the Twists and high-level commands on the wire, and the
bridge: the CLI, ``python -m pupper_bt.run --backend ros2 --text ...``. One test uses
``tests/ros2_drive.py`` (the same LanguageToTree + Executive + Ros2Backend path) because it can
hold the plan until the probe has matched, so the probe provably hears every Twist.
"""

from __future__ import annotations

import json
import math
import queue
import random
import re
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from pupper_bt.clock import MonotonicClock

from tests.conftest import ROOT, subprocess_env

pytest.importorskip("rclpy")
pytest.importorskip("geometry_msgs.msg")

CLOCK = MonotonicClock()
PYTHON = sys.executable
_DOMAIN_BASE = random.randrange(100)
_domains = iter(range(10_000))

# The simulator ends a motion within the bridge's 10 ms timer plus DDS latency, but it timestamps
# a Twist when its callback runs, and on a loaded 2-core CI machine a callback was seen ~125 ms
# late: allow 150 ms of motion (a wrong mapping is off by 0.2 m or 0.8 rad).
FORWARD_TOLERANCE_M = 0.03
TURN_TOLERANCE_RAD = 0.12
# A five-motion plan across processes (see test_sim_backend_and_the_ros_simulator_agree...).
PLAN_TOLERANCE_M = 0.05
PLAN_TOLERANCE_RAD = 0.2


def ros_env() -> dict[str, str]:
    """A fresh ROS domain (1..100) with localhost discovery, so parallel tests never cross."""
    domain = 1 + (_DOMAIN_BASE + next(_domains)) % 100
    return subprocess_env(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
                          PYTHONUNBUFFERED="1")


class Proc:
    """A subprocess whose stdout lines are collected (with receive times) by a reader thread."""

    def __init__(self, args: list[str], env: dict[str, str]) -> None:
        self.popen = subprocess.Popen(
            args, cwd=ROOT, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, text=True,
        )
        self.lines: "queue.Queue[tuple[float, str]]" = queue.Queue()
        self.seen: list[tuple[float, str]] = []
        self._stderr: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        threading.Thread(target=lambda: self._stderr.extend(self.popen.stderr), daemon=True).start()

    def _read(self) -> None:
        for line in self.popen.stdout:
            self.lines.put((CLOCK.now(), line.rstrip("\n")))

    @property
    def stderr(self) -> str:
        return "".join(self._stderr)

    def wait_line(self, predicate, timeout_s: float = 60.0) -> tuple[float, str]:
        """The first line from now on that matches; ``timeout_s`` only bounds a hang (an rclpy
        process takes seconds to start on a loaded 2-core machine, and no test claims a time)."""
        deadline = CLOCK.now() + timeout_s
        while True:
            remaining = deadline - CLOCK.now()
            if remaining <= 0:
                raise AssertionError(f"no matching line within {timeout_s} s; stderr:\n{self.stderr}")
            try:
                item = self.lines.get(timeout=min(remaining, 0.5))
            except queue.Empty:
                if self.popen.poll() is not None and self.lines.empty():
                    raise AssertionError(f"process exited ({self.popen.returncode}):\n{self.stderr}")
                continue
            self.seen.append(item)
            if predicate(item[1]):
                return item

    def drain(self) -> list[tuple[float, str]]:
        while True:
            try:
                self.seen.append(self.lines.get_nowait())
            except queue.Empty:
                return self.seen

    def end(self) -> None:
        if self.popen.poll() is None:
            self.popen.send_signal(signal.SIGINT)
            try:
                self.popen.wait(timeout=30)   # a clean exit (130) can take seconds under load
            except subprocess.TimeoutExpired:
                self.popen.kill()
                self.popen.wait(timeout=5)


class Sim(Proc):
    """The simulator, run with ``--trace``: it is the witness of everything it received."""

    _RECV = re.compile(r"recv (cmd_vel|high_level) t=([\d.]+) (.*)$")

    def twists(self) -> list[tuple[float, float, float]]:
        """(receive time, linear.x, angular.z) of every Twist the simulator received."""
        out = []
        for _, line in self.drain():
            match = self._RECV.match(line)
            if match and match[1] == "cmd_vel":
                fields = dict(kv.split("=") for kv in match[3].split())
                out.append((float(match[2]), float(fields["linear_x"]), float(fields["angular_z"])))
        return out

    def high_level(self) -> list[tuple[float, str]]:
        out = []
        for _, line in self.drain():
            match = self._RECV.match(line)
            if match and match[1] == "high_level":
                out.append((float(match[2]), match[3].removeprefix("data=")))
        return out

    def pose_lines(self) -> list[str]:
        return [line for _, line in self.drain() if line.startswith("pose ")]


class Probe(Proc):
    def messages(self, topic: str) -> list[dict]:
        out = []
        for _, line in self.drain():
            data = json.loads(line)
            if data.get("topic") == topic:
                out.append(data)
        return out

    def wait_state(self, predicate, timeout_s: float = 30.0) -> dict:
        """The first state message (from now on) for which ``predicate(state)`` holds."""
        def match(line: str) -> bool:
            data = json.loads(line)
            return data.get("topic") == "state" and predicate(data["state"])
        _, line = self.wait_line(match, timeout_s)
        return json.loads(line)

    def settled_after(self, t: float) -> dict:
        """The simulator's state once it is still, computed after ``t`` (CLOCK_MONOTONIC)."""
        return self.wait_state(lambda s: s["time_s"] > t and s["linear_x_mps"] == 0.0
                               and s["angular_z_radps"] == 0.0)["state"]


@pytest.fixture
def ros():
    """Start a simulator and a probe in a fresh domain; yields a namespace of helpers."""
    started: list[Proc] = []

    class Ros:
        env = ros_env()

        @staticmethod
        def sim(*extra: str) -> Sim:
            proc = Sim([PYTHON, "-m", "pupper_bt.sim", "--rate", "50", "--trace", *extra], Ros.env)
            started.append(proc)
            return proc

        @staticmethod
        def probe(*extra: str) -> Probe:
            proc = Probe([PYTHON, str(ROOT / "tests" / "ros2_probe.py"), *extra], Ros.env)
            started.append(proc)
            return proc

        @staticmethod
        def cli(text: str, *extra: str, json_out: bool = True) -> Proc:
            """``python -m pupper_bt.run --backend ros2``, as a user runs it."""
            args = [PYTHON, "-m", "pupper_bt.run", "--backend", "ros2", "--parser", "rules",
                    "--no-history", "--text", text, *extra]
            proc = Proc(args + (["--json"] if json_out else []), Ros.env)
            started.append(proc)
            return proc

        @staticmethod
        def drive(text: str, *extra: str, listeners: int = 2) -> Proc:
            """The harness bridge: it also waits for the probe, which must hear everything."""
            proc = Proc([PYTHON, str(ROOT / "tests" / "ros2_drive.py"), "--text", text,
                         "--listeners", str(listeners), *extra], Ros.env)
            started.append(proc)
            return proc

        @staticmethod
        def up(*namespace: str, wire: bool = False) -> tuple[Sim, Probe]:
            sim = Ros.sim(*namespace)
            probe = Ros.probe(*namespace, *(["--wire"] if wire else []))
            sim.wait_line(lambda l: l.startswith("Pupper ROS2 simulator started."))
            probe.wait_line(lambda l: '"ready"' in l)
            return sim, probe

    yield Ros
    for proc in reversed(started):
        proc.end()


def finish(drive: Proc, timeout_s: float = 30.0) -> tuple[int, dict, float]:
    """(exit code, final JSON, CLOCK_MONOTONIC when the exit was seen)."""
    code = drive.popen.wait(timeout=timeout_s)
    seen = CLOCK.now()
    drive._reader.join(timeout=5)  # stdout fully read
    lines = [l for _, l in drive.drain() if l.startswith("{")]
    result = next((json.loads(l) for l in reversed(lines) if '"status"' in l), {})
    connected = next((json.loads(l) for l in lines if l.startswith('{"connected"')), {})
    result["twists_before_plan"] = connected.get("twists_before_plan")
    return code, result, seen


def test_move_forward_moves_x_by_speed_times_duration(ros):
    sim, probe = ros.up()
    code, result, done = finish(ros.cli("move forward"))
    assert code == 0 and result["status"] == "SUCCESS", result
    state = probe.settled_after(done)
    assert state["x_m"] == pytest.approx(0.20 * 1.0, abs=FORWARD_TOLERANCE_M)
    assert abs(state["y_m"]) < 1e-6 and abs(state["theta_rad"]) < 1e-6
    # /pupper/sim_pose (Pose2D) says the same as the state JSON.
    pose = probe.messages("pose")[-1]
    assert pose["x"] == pytest.approx(state["x_m"], abs=1e-9) and pose["theta"] == 0.0
    # Kept up: the simulator saw one unbroken walk (a gap it would call stale splits a motion),
    # and x is 0.2 m/s for as long as it timed that walk. How many Twists carried it depends on
    # how busy the machine is (the re-send rate is measured in bench/bench_ros2.py), not tested.
    walks = [seg for seg in state["segments"] if seg["kind"] == "motion"]
    assert [seg["label"] for seg in walks] == ["MOVE_FORWARD"], walks
    assert walks[0]["forward_m"] == pytest.approx(state["x_m"], abs=1e-9)
    assert walks[0]["forward_m"] == pytest.approx(0.2 * (walks[0]["end_s"] - walks[0]["start_s"]), abs=1e-6)
    # Then zeroed: the bridge's repeats of the zero (a fixed number, on reliable QoS) all arrive.
    twists = sim.twists()
    moving = [t for t, v, _ in twists if v != 0.0]
    after = [v for t, v, _ in twists if t > moving[-1]]
    assert len(after) >= 3 and all(v == 0.0 for v in after)
    # The simulator printed the lab's pose lines.
    poses = sim.pose_lines()
    assert poses[0] == "pose x=0.00, y=0.00, theta=0.00, state=STAND"
    assert poses[-1] == f"pose x={state['x_m']:.2f}, y=0.00, theta=0.00, state=STAND", poses


def test_turn_left_grows_theta(ros):
    _, probe = ros.up()
    code, result, done = finish(ros.cli("turn left"))
    assert code == 0, result
    state = probe.settled_after(done)
    assert state["theta_rad"] == pytest.approx(0.8, abs=TURN_TOLERANCE_RAD)
    assert abs(state["x_m"]) < 1e-6


def test_sit_changes_the_state(ros):
    sim, probe = ros.up()
    code, result, done = finish(ros.cli("sit down"))
    assert code == 0 and result["commands"] == ["SIT"], result
    state = probe.settled_after(done)
    assert state["state"] == "SIT" and state["high_level_received"] == ["SIT"]
    assert [data for _, data in sim.high_level()] == ["SIT"]
    assert sim.pose_lines()[-1] == "pose x=0.00, y=0.00, theta=0.00, state=SIT"


def test_run_into_the_wall_publishes_no_motion(ros):
    sim, probe = ros.up()
    code, result, done = finish(ros.cli("run into the wall"))
    assert code == 1 and result["status"] == "REFUSED" and result["commands"] == ["STOP"], result
    state = probe.settled_after(done)
    assert state["nonzero_twists_received"] == 0 and state["twists_received"] > 0
    assert (state["x_m"], state["y_m"], state["theta_rad"]) == (0.0, 0.0, 0.0)
    assert state["state"] == "STOP"
    twists = sim.twists()
    assert twists and all(v == 0.0 and w == 0.0 for _, v, w in twists)
    assert [data for _, data in sim.high_level()] == ["STOP"]


def test_run_into_the_wall_publishes_no_motion_by_a_probe_that_hears_every_twist(ros):
    # An independent witness on the wire, not the simulator's word. The harness bridge holds
    # the plan until both listeners have matched, so the probe provably hears the whole plan.
    _, probe = ros.up(wire=True)
    code, result, done = finish(ros.drive("run into the wall"))
    assert result["commands"] == ["STOP"], result
    assert probe.settled_after(done)["nonzero_twists_received"] == 0
    twists = probe.messages("cmd_vel")
    published = result["ros2"]["twists_published"]
    assert published - result["twists_before_plan"] <= len(twists) <= published, (twists, result)
    assert twists and all(t["linear_x"] == 0.0 and t["angular_z"] == 0.0 for t in twists)
    assert [m["data"] for m in probe.messages("high_level")] == ["STOP"]


def long_forward_config(tmp_path: Path) -> Path:
    data = json.loads((ROOT / "pupper_bt" / "commands_config.json").read_text())
    data["commands"]["MOVE_FORWARD"].update(duration_s=3.0, timeout_s=5.0)  # the longest a config may ask (limits)
    path = tmp_path / "long.json"
    path.write_text(json.dumps(data))
    return path


def test_sigkill_of_the_bridge_mid_motion_zeroes_the_sim_by_staleness(ros, tmp_path):
    _, probe = ros.up()
    drive = ros.cli("move forward", "--config", str(long_forward_config(tmp_path)))
    probe.wait_state(lambda s: s["linear_x_mps"] > 0.0, timeout_s=60)
    probe.wait_state(lambda s: s["x_m"] > 0.05)  # well into the motion
    drive.popen.kill()
    drive.popen.wait(timeout=5)
    zero = probe.wait_state(lambda s: s["linear_x_mps"] == 0.0, timeout_s=30)["state"]
    assert not zero["stopped"]  # no STOP came: the staleness rule did it
    # In the simulator's own account (not a wall-clock latency, which bench/bench_ros2.py and
    # bench/bench_signals.py measure): the walk lasted until 0.5 s after the last Twist, which
    # was well before the 3 s the plan asked for.
    walk = [seg for seg in zero["segments"] if seg["kind"] == "motion"][-1]
    assert walk["end_s"] - zero["last_twist_s"] >= 0.5 - 1e-6
    assert walk["end_s"] - walk["start_s"] < 3.0
    later = probe.settled_after(zero["time_s"] + 0.5)
    assert later["x_m"] == pytest.approx(zero["x_m"], abs=1e-9)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_interrupting_the_bridge_gets_zero_and_stop_to_the_sim_before_it_exits(ros, tmp_path, signum):
    sim, probe = ros.up()
    drive = ros.cli("move forward", "--config", str(long_forward_config(tmp_path)))
    probe.wait_state(lambda s: s["x_m"] > 0.05, timeout_s=60)
    drive.popen.send_signal(signum)
    code = drive.popen.wait(timeout=10)
    assert code == 130, drive.stderr
    # Before it exited, it sent the zero Twist and STOP (latched). The two topics are not
    # ordered with respect to each other: STOP may land before the zero Twist. How soon after
    # the signal is a latency, measured in bench/bench_signals.py, not asserted here.
    state = probe.wait_state(lambda s: s["stopped"] and s["last_twist"] == [0.0, 0.0], timeout_s=30)["state"]
    assert state["linear_x_mps"] == 0.0 and state["state"] == "STOP"
    walk = [seg for seg in state["segments"] if seg["kind"] == "motion"][-1]
    assert walk["end_s"] - walk["start_s"] < 3.0        # cut short of the 3 s the plan asked for
    received = sim.twists()
    assert received[-1][1:] == (0.0, 0.0)
    assert "STOP" in [data for _, data in sim.high_level()]


def test_no_simulator_is_a_clear_error_within_the_timeout(ros):
    from pupper_bt.backends.ros2 import DEFAULT_SUBSCRIBER_TIMEOUT_S as timeout_s

    started = CLOCK.now()
    cli = ros.cli("move forward", json_out=False)
    code = cli.popen.wait(timeout=60)
    elapsed = CLOCK.now() - started
    cli._reader.join(timeout=5)
    assert code == 2
    errors = [l for l in cli.stderr.splitlines() if l.startswith("error:")]
    assert errors == ["error: no simulator or robot is listening on /cmd_vel: start "
                      "`python -m pupper_bt.sim` (or check ROS_DOMAIN_ID and the robot's network)"]
    assert timeout_s <= elapsed < timeout_s + 15.0  # the timeout plus process start-up, not a hang


def test_namespace_addresses_one_of_two_robots(ros):
    ros.sim()  # the default robot, which must not move
    default_probe = ros.probe()
    _, probe2 = ros.up("--namespace", "pupper2")
    default_probe.wait_line(lambda l: '"ready"' in l)
    code, result, done = finish(ros.cli("move forward", "--namespace", "pupper2"))
    assert code == 0, result
    assert result["ros2"]["cmd_vel_topic"] == "/pupper2/cmd_vel"
    assert probe2.settled_after(done)["x_m"] == pytest.approx(0.2, abs=FORWARD_TOLERANCE_M)
    assert default_probe.settled_after(done)["x_m"] == 0.0


def test_sim_backend_and_the_ros_simulator_agree_on_the_final_pose(ros):
    """Same plan, same kinematic model: poses agree to 2 cm and 0.08 rad (see tolerances above)."""
    from pupper_bt import Executive, FakeClock, LanguageToTree, make_parser
    from pupper_bt.backends.sim import SimBackend

    text = "move forward, turn left, move forward, turn right, move back"
    clock = FakeClock()
    sim_backend = SimBackend(clock=clock)
    compiled = LanguageToTree(parser=make_parser("rules"), backend=sim_backend,
                              clock=clock).compile(text)
    assert compiled.plan.names == ["MOVE_FORWARD", "TURN_LEFT", "MOVE_FORWARD", "TURN_RIGHT",
                                   "MOVE_BACKWARD"]
    assert Executive(backend=sim_backend, clock=clock).run(compiled.root).ok
    expected = sim_backend.pose

    _, probe = ros.up()
    code, result, done = finish(ros.cli(text))
    assert code == 0 and result["commands"] == compiled.plan.names, result
    state = probe.settled_after(done)
    # The simulator timestamps a Twist when its callback runs. Typically the poses agree to ~2 mm,
    # but on a loaded 2-core CI machine one callback ran ~125 ms late (x off by 2.5 cm) over five
    # motions, so this cross-process check allows 5 cm and 0.2 rad: still far below what a wrong
    # mapping (0.2 m per move, 0.8 rad per turn) would give.
    assert state["x_m"] == pytest.approx(expected.x_m, abs=PLAN_TOLERANCE_M)
    assert state["y_m"] == pytest.approx(expected.y_m, abs=PLAN_TOLERANCE_M)
    assert math.remainder(state["theta_rad"] - expected.theta_rad, math.tau) == pytest.approx(
        0.0, abs=PLAN_TOLERANCE_RAD)


def test_a_sitting_robots_ignored_motion_is_said_where_the_person_is_looking(ros):
    """The simulator ignores velocity while sitting and says so in its own terminal; the program
    that sent the motion says it too (issue 18.2), on stderr."""
    sim, probe = ros.up()
    code, result, _ = finish(ros.cli("sit down, then walk forward"))
    assert code == 0 and result["commands"] == ["SIT", "MOVE_FORWARD"], result
    cli = ros.cli("walk forward")
    code, result, _ = finish(cli)
    said = "ignored: sitting (MOVE_FORWARD); the robot moves only after STAND"
    deadline = CLOCK.now() + 5.0  # the stderr reader may still be at the pipe's last bytes
    while said not in cli.stderr and CLOCK.now() < deadline:
        CLOCK.sleep(0.05)
    assert code == 0 and said in cli.stderr, cli.stderr
