"""Cold start of the CLI against the bare import of its core dependencies, paired run by run.

Run: .venv/bin/python bench/bench_startup.py [N]. It alternates ``python -m pupper_bt.run
--dry-run --text ...`` (A) with ``python -c "import py_trees, pydantic, requests"`` (B), so a drift
in the machine's speed hits both alike, and prints each one's median and the median of the
paired ratios A/B (issue 19's target: at most 1.2x). Heavy dependencies (rclpy, faster_whisper,
llama_cpp, ctranslate2, sounddevice) must stay lazy: the last column names any that were imported.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CLI = [sys.executable, "-m", "pupper_bt.run", "--dry-run", "--text", "turn left and sit",
       "--no-history", "-q"]
BARE = [sys.executable, "-c", "import py_trees, pydantic, requests"]


def _once(cmd: list[str], env: dict[str, str]) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, env=env, cwd=ROOT, check=True, capture_output=True)
    return time.perf_counter() - start


def main() -> None:
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    env = dict(os.environ, PYTHONPATH=str(ROOT), OLLAMA_URL="http://127.0.0.1:9/api/generate")
    _once(CLI, env), _once(BARE, env)  # warm the page cache and .pyc files
    cli, bare = [], []
    for _ in range(runs):
        cli.append(_once(CLI, env))
        bare.append(_once(BARE, env))
    ratio = statistics.median(a / b for a, b in zip(cli, bare))
    modules = subprocess.run(
        [sys.executable, "-X", "importtime", *CLI[1:]], env=env, cwd=ROOT, capture_output=True,
        text=True).stderr
    heavy = [m for m in ("rclpy", "faster_whisper", "llama_cpp", "ctranslate2", "sounddevice")
             if f" {m}\n" in modules or f" {m}." in modules]
    print("| cold start --dry-run --text | bare import py_trees+pydantic+requests | ratio (paired "
          "median) | runs | heavy modules imported |")
    print("|---|---|---|---|---|")
    print(f"| median {statistics.median(cli) * 1000:.0f} ms (max {max(cli) * 1000:.0f}) | "
          f"median {statistics.median(bare) * 1000:.0f} ms | {ratio:.2f}x | {runs} | "
          f"{', '.join(heavy) or 'none'} |")


if __name__ == "__main__":
    main()
