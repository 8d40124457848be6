"""Shutdown under signal bursts, over real ROS 2: no SIGABRT, exit 130, STOP reaches the robot.

Run: .venv/bin/python bench/bench_signals.py [--runs N] [--burst 20] [--root CHECKOUT]
     (needs the ``ros2`` extra; about 3 s per run)

Starts one ``python -m pupper_bt.sim --trace`` in a private ROS domain (localhost discovery), then
N times: ``python -m pupper_bt.run --backend ros2 --text ...`` *with SIGINT inherited as ignored*
(what ``cmd &`` in a script does), waits until the simulator receives its first non-zero Twist,
and sends a burst of SIGINT/SIGTERM/SIGHUP (``--burst`` signals, 1-15 ms apart, random) so that
signals land during the plan *and* during the shutdown. Per run it records the exit code, whether
the process aborted (SIGABRT, "terminate called without an active exception"), printed a
traceback, kept its JSON record, and whether the simulator received STOP and zero velocity after
the burst began. Then N times the same burst on simulators started with SIGINT ignored.

``--root`` runs another checkout (e.g. ``--root /work/main`` to measure the code before a fix).
"""

from __future__ import annotations

import argparse
import json
import os
import random
import re
import signal
import subprocess
import sys
import threading
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pupper_bt.clock import MonotonicClock  # noqa: E402

CLOCK = MonotonicClock()
_RECV = re.compile(r"recv (cmd_vel|high_level) t=([\d.]+) (.*)$")
SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
PLAN = "move forward then turn left then move forward then turn right"


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # as a non-interactive shell's `&` leaves it


class Lines:
    """A subprocess's stdout lines with receive times, read by a thread."""

    def __init__(self, proc: subprocess.Popen) -> None:
        self.proc = proc
        self.lines: list[tuple[float, str]] = []
        self.changed = threading.Condition()
        self.stderr = ""
        threading.Thread(target=self._read, daemon=True).start()
        threading.Thread(target=self._read_err, daemon=True).start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            with self.changed:
                self.lines.append((CLOCK.now(), line.rstrip("\n")))
                self.changed.notify_all()

    def _read_err(self) -> None:
        self.stderr = self.proc.stderr.read()

    def wait_for(self, predicate, timeout_s: float) -> tuple[float, str] | None:
        deadline = CLOCK.now() + timeout_s
        seen = 0
        with self.changed:
            while True:
                for item in self.lines[seen:]:
                    if predicate(item):
                        return item
                seen = len(self.lines)
                remaining = deadline - CLOCK.now()
                if remaining <= 0 or self.proc.poll() is not None and seen == len(self.lines):
                    return None
                self.changed.wait(min(remaining, 0.1))


def burst(proc: subprocess.Popen, count: int, rng: random.Random) -> None:
    pause = threading.Event()
    for i in range(count):
        if proc.poll() is not None:
            return
        try:
            proc.send_signal(SIGNALS[i % len(SIGNALS)])
        except ProcessLookupError:
            return
        pause.wait(rng.uniform(0.001, 0.015))


def env_for(root: Path, domain: int) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(root)
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               PYTHONUNBUFFERED="1")
    return env


def start_sim(root: Path, env: dict[str, str], *, ignore_sigint: bool) -> Lines:
    proc = subprocess.Popen(
        [sys.executable, "-m", "pupper_bt.sim", "--trace", "--rate", "20"], cwd=root, env=env,
        stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        preexec_fn=_ignore_sigint if ignore_sigint else None)
    sim = Lines(proc)
    if sim.wait_for(lambda item: item[1].startswith("Pupper ROS2 simulator started."), 20) is None:
        raise SystemExit(f"the simulator did not start:\n{sim.stderr}")
    return sim


def cli_run(root: Path, env: dict[str, str], sim: Lines, burst_size: int, rng: random.Random) -> dict:
    begun = CLOCK.now()
    proc = subprocess.Popen(
        [sys.executable, "-m", "pupper_bt.run", "--backend", "ros2", "--parser", "rules",
         "--no-history", "--json", "--text", PLAN],
        cwd=root, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, preexec_fn=_ignore_sigint)
    cli = Lines(proc)

    def moving(item: tuple[float, str]) -> bool:
        match = _RECV.match(item[1])
        return bool(item[0] > begun and match and match[1] == "cmd_vel"
                    and "linear_x=0.000" not in match[3])

    if sim.wait_for(moving, 20) is None:
        proc.kill()
        return {"error": "never moved", "stderr": cli.stderr}
    fired = CLOCK.now()
    burst(proc, burst_size, rng)
    try:
        code = proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        code = "hung"
    stopped = sim.wait_for(lambda item: item[0] > fired and item[1].endswith("data=STOP"), 3)
    cli.wait_for(lambda item: item[1].startswith("{"), 2)
    record = next((json.loads(l) for _, l in cli.lines if l.startswith("{")), None)
    return {"code": code, "abort": code == -signal.SIGABRT or "terminate called" in cli.stderr,
            "traceback": "Traceback" in cli.stderr, "record": record is not None,
            "status": record and record.get("status"), "stop_received": stopped is not None,
            "stderr": cli.stderr[-300:]}


def sim_run(root: Path, env: dict[str, str], burst_size: int, rng: random.Random) -> dict:
    sim = start_sim(root, env, ignore_sigint=True)
    burst(sim.proc, burst_size, rng)
    try:
        code = sim.proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        sim.proc.kill()
        code = "hung"
    return {"code": code, "abort": code == -signal.SIGABRT or "terminate called" in sim.stderr,
            "traceback": "Traceback" in sim.stderr, "stderr": sim.stderr[-300:]}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=10)
    p.add_argument("--burst", type=int, default=20)
    p.add_argument("--root", type=Path, default=ROOT)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--signals", default="INT,TERM,HUP", help="which signals, cycled (default INT,TERM,HUP)")
    args = p.parse_args()
    global SIGNALS
    SIGNALS = tuple(getattr(signal, f"SIG{name.strip().upper()}") for name in args.signals.split(","))
    rng = random.Random(args.seed)
    env = env_for(args.root.resolve(), 1 + random.randrange(100))
    sim = start_sim(args.root, env, ignore_sigint=False)
    try:
        cli = [cli_run(args.root, env, sim, args.burst, rng) for _ in range(args.runs)]
    finally:
        sim.proc.send_signal(signal.SIGINT)
        sim.proc.wait(timeout=10)
    sims = [sim_run(args.root, env, args.burst, rng) for _ in range(args.runs)]
    for name, runs in (("cli --backend ros2", cli), ("python -m pupper_bt.sim", sims)):
        codes: dict[str, int] = {}
        for run in runs:
            codes[str(run.get("code"))] = codes.get(str(run.get("code")), 0) + 1
        print(f"{name}: {len(runs)} runs x {args.burst} signals {args.signals} (SIGINT inherited ignored)")
        print(f"  exit codes: {codes}")
        print(f"  SIGABRT/terminate: {sum(bool(r.get('abort')) for r in runs)}, "
              f"tracebacks: {sum(bool(r.get('traceback')) for r in runs)}")
        if name.startswith("cli"):
            print(f"  JSON record kept: {sum(bool(r.get('record')) for r in runs)}/{len(runs)}, "
                  f"STOP received by the simulator after the burst: "
                  f"{sum(bool(r.get('stop_received')) for r in runs)}/{len(runs)}")
        for run in runs:
            if run.get("abort") or run.get("traceback") or run.get("code") != 130:
                print("  e.g.:", run.get("code"), run.get("stderr", "").strip().splitlines()[-1:])
                break
    bad = [r for r in cli + sims if r.get("abort") or r.get("code") != 130]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
