"""ROS 2, real processes on a private domain: signal bursts never abort the bridge or the simulator,
STOP still reaches the simulator, and a simulator that vanishes mid-plan fails the command."""

from __future__ import annotations

import json
import signal
import subprocess
import threading

import pytest

pytest.importorskip("rclpy")
pytest.importorskip("geometry_msgs.msg")

from tests.conftest import ROOT  # noqa: E402
from tests.test_ros2_integration import PYTHON, Proc, Sim, finish, ros_env  # noqa: E402

BURST = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP) * 7  # 21 signals
PLAN = "move forward then turn left then move forward then turn right"


class IgnoringSigint(Proc):
    """A Proc started with SIGINT inherited as ignored (``cmd &`` from a script)."""

    def __init__(self, args, env) -> None:
        original = subprocess.Popen

        def popen(*a, **kw):
            return original(*a, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN), **kw)

        subprocess.Popen = popen
        try:
            super().__init__(args, env)
        finally:
            subprocess.Popen = original


class IgnoringSim(IgnoringSigint, Sim):
    pass


def fire(proc: subprocess.Popen) -> None:
    pause = threading.Event()
    for signum in BURST:
        if proc.poll() is not None:
            return
        proc.send_signal(signum)
        pause.wait(0.005)


@pytest.fixture
def env():
    return ros_env()


@pytest.fixture
def sim(env):
    proc = Sim([PYTHON, "-m", "pupper_bt.sim", "--rate", "20", "--trace"], env)
    proc.wait_line(lambda l: l.startswith("Pupper ROS2 simulator started."))
    yield proc
    proc.end()


def moving(line: str) -> bool:
    return line.startswith("recv cmd_vel") and "linear_x=0.000" not in line


def cli(env, *extra: str) -> Proc:
    return IgnoringSigint([PYTHON, "-m", "pupper_bt.run", "--backend", "ros2", "--parser", "rules",
                           "--no-history", "--json", "--text", PLAN, *extra], env)


@pytest.mark.parametrize("run", range(3))
def test_a_signal_burst_mid_plan_stops_the_robot_and_exits_130(env, sim, run):
    bridge = cli(env)
    sim.wait_line(moving, timeout_s=60)
    fire(bridge.popen)
    code, result, _ = finish(bridge)
    assert code == 130, bridge.stderr           # not -6 (SIGABRT), not killed by a late signal
    assert "terminate called" not in bridge.stderr and "Traceback" not in bridge.stderr
    assert result["status"] == "PREEMPTED" and result["signals"][0] in ("SIGINT", "SIGTERM", "SIGHUP")
    sim.wait_line(lambda l: l.startswith("recv high_level") and l.endswith("data=STOP"), timeout_s=30)
    assert result["events"][-1] == "stop"


def test_the_simulator_survives_a_burst_with_sigint_inherited_ignored(env):
    proc = IgnoringSim([PYTHON, "-m", "pupper_bt.sim", "--rate", "20"], env)
    proc.wait_line(lambda l: l.startswith("Pupper ROS2 simulator started."))
    fire(proc.popen)
    code = proc.popen.wait(timeout=20)
    assert code == 130, proc.stderr
    assert "terminate called" not in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.parametrize("how", [signal.SIGKILL, signal.SIGTERM], ids=["killed", "terminated"])
def test_a_simulator_that_vanishes_mid_plan_fails_the_command(env, how):
    sim = Sim([PYTHON, "-m", "pupper_bt.sim", "--rate", "20", "--trace"], env)
    try:
        sim.wait_line(lambda l: l.startswith("Pupper ROS2 simulator started."))
        bridge = cli(env)
        sim.wait_line(moving, timeout_s=60)
        sim.popen.send_signal(how)
        sim.popen.wait(timeout=10)
        code, result, _ = finish(bridge)
    finally:
        sim.end()
    assert code == 1, bridge.stderr
    assert result["status"] == "FAILURE", result
    failed = [o for o in result["outcomes"] if o["status"] == "FAILURE"]
    assert failed and ("simulator stopped reporting" in failed[0]["reason"]
                       or "nothing listens" in failed[0]["reason"]), result["outcomes"]
    assert [o["status"] for o in result["outcomes"]][-1] == "NOT_RUN"  # the rest never ran
    assert json.dumps(result)  # the record is intact
