"""The lab's ROS 2 tools: colcon build, `python -m pupper_bt.topic`, and `--plot`, timed.

Run: .venv/bin/python bench/bench_lab_tools.py [N]   (needs the ros2, colcon and plot extras;
about 60 s for N=3)

* colcon:     `colcon build --packages-select llm_pupper_sim` in a fresh copy of src/ (wall time);
* list:       `python -m pupper_bt.topic list` wall time (1 s of that is its discovery wait);
* pub->sim:   `pub --once /pupper/high_level_command std_msgs/msg/String "{data: 'SIT'}"`:
              the publisher printing "publishing #1" -> the simulator (run with --trace) printing
              that it received it, both seen on this process's CLOCK_MONOTONIC (pipe latency
              included); and the publisher's launch -> the simulator's receipt (Python start,
              rclpy start, discovery, waiting for the subscriber);
* rate->pose: `pub --rate 10 /cmd_vel ... x: 0.2` launched -> the simulator prints a changed
              `pose x=` line;
* plot:       `python -m pupper_bt.run --backend sim --text ...` with and without `--plot`
              (.svg and .png), wall time; the difference is matplotlib's import and the drawing.
"""

from __future__ import annotations

import os
import queue
import random
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pupper_bt import MonotonicClock  # noqa: E402

CLOCK = MonotonicClock()
PY = sys.executable
BIN = Path(PY).parent
FORWARD = "{linear: {x: 0.2, y: 0.0, z: 0.0}, angular: {x: 0.0, y: 0.0, z: 0.0}}"


def env() -> dict[str, str]:
    e = dict(os.environ)
    e.update(ROS_DOMAIN_ID=str(random.randrange(101, 200)), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
             PYTHONUNBUFFERED="1", PYTHONPATH=str(ROOT), PATH=f"{BIN}{os.pathsep}{e.get('PATH', '')}")
    return e


class Lines:
    def __init__(self, args, e):
        self.p = subprocess.Popen(args, cwd=ROOT, env=e, stdout=subprocess.PIPE,
                                  stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL, text=True)
        self.q: queue.Queue = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.p.stdout:
            self.q.put((CLOCK.now(), line.rstrip("\n")))

    def wait(self, pred, timeout=30.0):
        end = CLOCK.now() + timeout
        while CLOCK.now() < end:
            try:
                t, line = self.q.get(timeout=0.5)
            except queue.Empty:
                continue
            if pred(line):
                return t
        raise RuntimeError("timed out")

    def end(self):
        if self.p.poll() is None:
            self.p.send_signal(2)
            try:
                self.p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.p.kill()


def wall(args, e=None) -> float:
    start = CLOCK.now()
    subprocess.run(args, cwd=ROOT, env=e or env(), capture_output=True, check=True,
                   stdin=subprocess.DEVNULL, timeout=300)
    return CLOCK.now() - start


def show(name: str, values: list[float], unit: str = "s") -> None:
    scale = 1000.0 if unit == "ms" else 1.0
    vals = [v * scale for v in values]
    print(f"{name:<34} median {statistics.median(vals):8.1f} {unit}   min {min(vals):8.1f}   "
          f"max {max(vals):8.1f}   (n={len(vals)})")


def main(n: int) -> None:
    colcon = shutil.which("colcon", path=f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}")
    builds = []
    for _ in range(n):
        with tempfile.TemporaryDirectory() as tmp:
            shutil.copytree(ROOT / "src" / "llm_pupper_sim", Path(tmp) / "src" / "llm_pupper_sim")
            start = CLOCK.now()
            subprocess.run([colcon, "build", "--packages-select", "llm_pupper_sim"], cwd=tmp,
                           capture_output=True, check=True, env=env())
            builds.append(CLOCK.now() - start)
    show("colcon build", builds)

    e = env()
    sim = Lines([PY, "-m", "pupper_bt.sim", "--trace"], e)
    sim.wait(lambda l: l.startswith("pose"))
    lists, deliver, launch, rate = [], [], [], []
    try:
        for i in range(n):
            lists.append(wall([PY, "-m", "pupper_bt.topic", "list"], e))
            word = ("SIT", "STAND")[i % 2]
            started = CLOCK.now()
            pub = Lines([PY, "-m", "pupper_bt.topic", "pub", "--once", "/pupper/high_level_command",
                         "std_msgs/msg/String", "{data: '%s'}" % word], e)
            published = pub.wait(lambda l: l.startswith("publishing #1"))
            received = sim.wait(lambda l: l.startswith("recv high_level") and l.endswith(word))
            pub.end()
            deliver.append(received - published)
            launch.append(received - started)
            if word == "SIT":
                continue
            started = CLOCK.now()
            pub = Lines([PY, "-m", "pupper_bt.topic", "pub", "--rate", "10", "/cmd_vel",
                         "geometry_msgs/msg/Twist", FORWARD], e)
            moved = sim.wait(lambda l: l.startswith("pose x=") and "state=STAND" in l
                             and not l.startswith("pose x=0.00"))
            rate.append(moved - started)
            pub.end()
            sim.wait(lambda l: l.startswith("pose"), timeout=5)
    finally:
        sim.end()
    show("topic list (wall)", lists)
    show("pub --once: printed -> sim recv", deliver, "ms")
    show("pub --once: launch -> sim recv", launch)
    if rate:
        show("pub --rate 10: launch -> pose x moves", rate)

    text = "move forward, turn left, move forward, turn right, move backward"
    base = [PY, "-m", "pupper_bt.run", "--backend", "sim", "--parser", "rules", "--no-history",
            "-q", "--text", text]
    with tempfile.TemporaryDirectory() as tmp:
        plain = [wall(base) for _ in range(n)]
        svg = [wall(base + ["--plot", str(Path(tmp) / "p.svg")]) for _ in range(n)]
        png = [wall(base + ["--plot", str(Path(tmp) / "p.png")]) for _ in range(n)]
    show("run --backend sim (no plot)", plain)
    show("run --backend sim --plot .svg", svg)
    show("run --backend sim --plot .png", png)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
