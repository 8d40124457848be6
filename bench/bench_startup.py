"""Cold start of the CLI against the bare import of its core dependencies, paired run by run.

Run: .venv/bin/python bench/bench_startup.py [N]. It alternates ``python -m pupper_bt.run
--dry-run --text ...`` (A) with ``python -c "import py_trees, pydantic, requests"`` (B), so a drift
in the machine's speed hits both alike, and prints each one's median and the median of the
paired ratios A/B (issue 19's target: at most 1.2x). Heavy dependencies (rclpy, faster_whisper,
llama_cpp, ctranslate2, sounddevice) must stay lazy: the last column names any that were imported.

A user's start reads the grammar, its automaton, the vocabulary and the validated config from the
per-user cache (pupper_bt/cache.py) that their first run wrote: the warm-up run writes it here, in
a temporary directory, and .pyc files are written as an installed package has them (a
PYTHONDONTWRITEBYTECODE in the environment is dropped). The second row is a start without the
cache (PUPPER_BT_CACHE=off), what the very first run after an install or a grammar edit costs.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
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


def _paired(cli_env: dict[str, str], bare_env: dict[str, str], runs: int) -> tuple[list, list]:
    _once(CLI, cli_env), _once(BARE, bare_env)  # warm the page cache, .pyc files and the cache
    cli, bare = [], []
    for _ in range(runs):
        cli.append(_once(CLI, cli_env))
        bare.append(_once(BARE, bare_env))
    return cli, bare


def main() -> None:
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    env = dict(os.environ, PYTHONPATH=str(ROOT), OLLAMA_URL="http://127.0.0.1:9/api/generate")
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    with tempfile.TemporaryDirectory(prefix="pupper_bt-bench-cache-") as cache:
        warm = dict(env, PUPPER_BT_CACHE=cache)
        rows = [("warm cache (every start after the first)", *_paired(warm, env, runs)),
                ("no cache (PUPPER_BT_CACHE=off)", *_paired(dict(env, PUPPER_BT_CACHE="off"), env,
                                                           runs))]
        modules = subprocess.run(
            [sys.executable, "-X", "importtime", *CLI[1:]], env=warm, cwd=ROOT, capture_output=True,
            text=True).stderr
    heavy = [m for m in ("rclpy", "faster_whisper", "llama_cpp", "ctranslate2", "sounddevice")
             if f" {m}\n" in modules or f" {m}." in modules]
    print("| start | new process: --dry-run --text | bare import py_trees+pydantic+requests | ratio "
          "(paired median) | runs | heavy modules imported |")
    print("|---|---|---|---|---|---|")
    for name, cli, bare in rows:
        ratio = statistics.median(a / b for a, b in zip(cli, bare))
        print(f"| {name} | median {statistics.median(cli) * 1000:.0f} ms (max {max(cli) * 1000:.0f}) "
              f"| median {statistics.median(bare) * 1000:.0f} ms | {ratio:.2f}x | {runs} | "
              f"{', '.join(heavy) or 'none'} |")


if __name__ == "__main__":
    main()
