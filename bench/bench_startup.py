"""Cold start of the CLI: `python -m pupper_bt.run --dry-run --text ...`, median of N runs.

Run: .venv/bin/python bench/bench_startup.py [N]. The target is under 1 s on a 2-core machine;
heavy dependencies (rclpy, faster_whisper, llama_cpp, requests for LLMs) must stay lazy.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    env = dict(os.environ, PYTHONPATH=str(ROOT), OLLAMA_URL="http://127.0.0.1:9/api/generate")
    cmd = [sys.executable, "-m", "pupper_bt.run", "--dry-run", "--text", "turn left and sit",
           "--no-history", "-q"]
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(cmd, env=env, cwd=ROOT, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    modules = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "pupper_bt.run", "--dry-run", "--text", "sit",
         "--no-history", "-q"], env=env, cwd=ROOT, capture_output=True, text=True).stderr
    heavy = [m for m in ("rclpy", "faster_whisper", "llama_cpp", "ctranslate2", "sounddevice")
             if f" {m}\n" in modules or f" {m}." in modules]
    print(f"| cold start --dry-run | median {statistics.median(times) * 1000:.0f} ms | "
          f"max {max(times) * 1000:.0f} ms | {runs} runs | heavy modules imported: {heavy or 'none'} |")


if __name__ == "__main__":
    main()
