"""ROS 2 latency: from the behaviour tree to the simulator, over real DDS between two processes.

Run: .venv/bin/python bench/bench_ros2.py [N]   (needs the ``ros2`` extra; about 25 s for N=20)

Starts ``python -m pupper_bt.sim --trace`` in a private ROS domain (localhost discovery); the sim
prints every message it receives with its CLOCK_MONOTONIC receive time, which this process
compares with its own CLOCK_MONOTONIC (one clock for all processes on Linux). In-process it runs
real trees on the Executive with a Ros2Backend and measures, per trial:

* start:    a MOVE_FORWARD behaviour starting (``backend.start`` called from ``initialise``)
            -> the sim receives the first non-zero Twist;
* end:      the motion's deadline (start + duration_s) -> the sim receives the zero Twist;
* STOP:     a STOP behaviour starting while a motion runs -> the sim receives zero velocity;
* preempt:  ``Executive.request_stop()`` mid-motion (what Ctrl+C/SIGTERM do) -> the sim receives
            zero velocity (includes waiting for the next 20 Hz tick);
* stop():   ``backend.stop()`` called by that preemption -> the sim receives zero velocity;
* gap:      the interval between consecutive non-zero Twists the sim receives during a motion
            (the bridge re-publishes at 20 Hz; the sim calls a Twist older than 0.5 s stale).

Aim: start and STOP/preemption under 50 ms median.
"""

from __future__ import annotations

import os
import random
import re
import statistics
import subprocess
import sys
import threading
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pupper_bt import Command, Executive, MonotonicClock, load_config  # noqa: E402
from pupper_bt.backends import make_backend  # noqa: E402
from pupper_bt.compiler import build_tree  # noqa: E402

_RECV = re.compile(r"recv cmd_vel t=(?P<t>[\d.]+) linear_x=(?P<v>-?[\d.]+) angular_z=(?P<w>-?[\d.]+)")


class SimTrace:
    """The simulator subprocess and the Twists it reports receiving."""

    def __init__(self, env: dict[str, str]) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "pupper_bt.sim", "--trace", "--rate", "20"],
            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
        )
        self.twists: list[tuple[float, float, float]] = []
        self.started = threading.Event()
        self._lock = threading.Lock()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            if line.startswith("Pupper ROS2 simulator started."):
                self.started.set()
            match = _RECV.match(line)
            if match:
                with self._lock:
                    self.twists.append((float(match["t"]), float(match["v"]), float(match["w"])))

    def moving_between(self, start: float, end: float) -> list[float]:
        with self._lock:
            return [t for t, v, w in self.twists if start <= t <= end and (v != 0.0 or w != 0.0)]

    def first(self, after: float, moving: bool, clock: MonotonicClock, timeout_s: float = 2.0) -> float:
        """Receive time of the first (non-)zero Twist received after ``after``."""
        deadline = clock.now() + timeout_s
        while clock.now() < deadline:
            with self._lock:
                for t, v, w in self.twists:
                    if t >= after and ((v != 0.0 or w != 0.0) == moving):
                        return t
            clock.sleep(0.005)
        raise RuntimeError("the simulator never received the expected Twist")

    def close(self) -> None:
        self.proc.terminate()
        self.proc.wait(timeout=5)


def stats(name: str, values_s: list[float]) -> str:
    ms = sorted(v * 1000 for v in values_s)
    p90 = ms[min(len(ms) - 1, int(round(0.9 * (len(ms) - 1))))]
    return (f"| {name} | median {statistics.median(ms):.1f} ms | p90 {p90:.1f} ms | "
            f"max {ms[-1]:.1f} ms | {len(ms)} |")


def main() -> None:
    trials = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    env = dict(os.environ, PYTHONPATH=str(ROOT), ROS_DOMAIN_ID=str(random.randrange(1, 101)),
               ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    os.environ.update(ROS_DOMAIN_ID=env["ROS_DOMAIN_ID"], ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    clock = MonotonicClock()
    sim = SimTrace(env)
    if not sim.started.wait(30):
        raise SystemExit("the simulator did not start")
    config = load_config()
    short = config.spec(Command.MOVE_FORWARD).model_copy(update={"duration_s": 0.3, "timeout_s": 2.0})
    long = config.spec(Command.MOVE_FORWARD).model_copy(update={"duration_s": 5.0, "timeout_s": 6.0})
    commands = dict(config.commands)
    commands[Command.MOVE_FORWARD] = short
    short_config = config.model_copy(update={"commands": commands})
    commands = dict(config.commands)
    commands[Command.MOVE_FORWARD] = long
    long_config = config.model_copy(update={"commands": commands})

    backend = make_backend("ros2", clock=clock, config=config)
    marks: dict[str, float] = {}
    original_start, original_stop = backend.start, backend.stop

    def start(command, spec=None):
        marks[f"start {Command(command).value}"] = clock.now()
        original_start(command, spec)

    def stop():
        marks.setdefault("stop()", clock.now())
        original_stop()

    backend.start, backend.stop = start, stop
    results: dict[str, list[float]] = {
        k: [] for k in ("start", "end", "STOP", "preempt", "stop()", "gap")}
    try:
        backend.connect()
        for trial in range(trials + 1):  # trial 0 warms up and is not counted
            keep = trial > 0
            # start and end of a short motion
            marks.clear()
            executive = Executive(backend=backend, clock=clock)
            assert executive.run(build_tree([Command.MOVE_FORWARD], backend=backend, clock=clock,
                                            config=short_config)).ok
            t0 = marks["start MOVE_FORWARD"]
            first = sim.first(t0, True, clock)
            zero = sim.first(first, False, clock)
            if keep:
                results["start"].append(first - t0)
                results["end"].append(zero - (t0 + short.duration_s))
                moving = sim.moving_between(first, zero)
                results["gap"].extend(b - a for a, b in zip(moving, moving[1:]))
            # a STOP behaviour while a motion runs
            backend.start(Command.MOVE_FORWARD, long)
            sim.first(clock.now(), True, clock)
            clock.sleep(0.2)
            marks.clear()
            assert executive.run(build_tree([Command.STOP], backend=backend, clock=clock)).ok
            t_stop = marks["start STOP"]
            if keep:
                results["STOP"].append(sim.first(t_stop, False, clock) - t_stop)
            # pre-emption (Ctrl+C / SIGTERM path) mid-motion
            marks.clear()
            requested: list[float] = []

            def preempt() -> None:
                requested.append(clock.now())
                executive.request_stop()

            # A random phase against the 20 Hz tick, as a real Ctrl+C has.
            timer = threading.Timer(0.3 + random.uniform(0.0, 0.05), preempt)
            timer.start()
            report = executive.run(build_tree([Command.MOVE_FORWARD], backend=backend, clock=clock,
                                              config=long_config))
            timer.join()
            assert report.status == "PREEMPTED", report
            zero = sim.first(requested[0], False, clock)
            if keep:
                results["preempt"].append(zero - requested[0])
                results["stop()"].append(sim.first(marks["stop()"], False, clock) - marks["stop()"])
            clock.sleep(0.1)
    finally:
        backend.close()
        sim.close()
    print("| what (behaviour -> simulator receives) | median | p90 | max | n |")
    print("|---|---|---|---|---|")
    print(stats("start: behaviour starts -> first non-zero Twist", results["start"]))
    print(stats("end: motion deadline -> zero Twist", results["end"]))
    print(stats("STOP behaviour starts -> zero Twist", results["STOP"]))
    print(stats("preemption requested -> zero Twist (incl. next tick)", results["preempt"]))
    print(stats("backend.stop() -> zero Twist", results["stop()"]))
    print(stats("gap between re-published Twists at the sim", results["gap"]))


if __name__ == "__main__":
    main()
