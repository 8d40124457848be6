"""``--pin`` for the voice benchmarks: one core (``taskset -c 0``) with a CPU burner on the other.

A stand-in for a Pi-class machine: the listener, its decoder and the model all share core 0 while
core 1 is busy, so nothing borrows the second core. ``conditions()`` says what the run had.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from contextlib import contextmanager

_ENV = "PUPPER_BENCH_PINNED"


@contextmanager
def pinned(enabled: bool):
    """Re-run this script under ``taskset -c 0`` (once), then keep core 1 busy while it runs."""
    if not enabled:
        yield
        return
    if os.environ.get(_ENV) != "1":
        if shutil.which("taskset") is None:
            sys.exit("--pin needs taskset (util-linux): sudo apt install util-linux")
        os.execvpe("taskset", ["taskset", "-c", "0", sys.executable, *sys.argv], {**os.environ, _ENV: "1"})
    burner = subprocess.Popen([sys.executable, "-c", "import os\nos.sched_setaffinity(0, {1})\nwhile True: pass"],
                              env={k: v for k, v in os.environ.items() if k != _ENV})
    try:
        yield
    finally:
        burner.kill()
        burner.wait()


def conditions(pin: bool) -> str:
    """One phrase for the printout: cores, pinning, and the load average when it ended."""
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    where = "pinned to core 0 (taskset -c 0), a CPU burner on core 1" if pin else \
        f"{len(os.sched_getaffinity(0))} cores, not pinned"
    return f"{where}; load average {load} (1/5/15 min) on a machine shared with other work"
