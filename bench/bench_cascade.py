"""The ``--parser auto`` cascade: which stage answers how many requests, and how fast.

    .venv/bin/python bench/bench_cascade.py                 # loopback stand-in for Ollama
    .venv/bin/python bench/bench_cascade.py --ollama        # the real Ollama at OLLAMA_URL

Every case of the rule parser's table goes through the same guard the CLI uses
(``LanguageToTree(parser=CascadeParser(...)).decide(text)``). A request whose rule reading is
verified is answered by the rules at once; only an unverified one is sent to the model stage. With
no Ollama on this machine, the model stage is a loopback HTTP server that answers ``STOP`` at once,
so its latency here is the cascade's own cost (probe once, then one HTTP round trip), not a model's.
Prints a markdown table: stage, requests answered, median and p90 latency.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from pupper_bt import FakeClock, LanguageToTree, MockBackend, load_config  # noqa: E402
from pupper_bt.clock import MonotonicClock  # noqa: E402
from pupper_bt.parsers.auto import CascadeParser  # noqa: E402

CASES = ROOT / "pupper_bt" / "data" / "rule_cases.csv"


def _quantile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ollama", action="store_true", help="use the Ollama at OLLAMA_URL as the model")
    args = p.parse_args(argv)
    with CASES.open(newline="", encoding="utf-8") as handle:
        cases = [row["command"] for row in csv.DictReader(handle)]

    server = None
    options = {}
    if not args.ollama:
        from fake_llm_server import FakeLLMServer, ollama_generate, ollama_tags

        server = FakeLLMServer().start()
        server.script("GET", "/api/tags", ollama_tags("llama3.2:3b"))
        server.script("POST", "/api/generate", ollama_generate("STOP"))
        options = {"url": server.url, "model": "llama3.2:3b"}
    config = load_config()
    fake = FakeClock()
    compiler = LanguageToTree(parser=CascadeParser(config=config, **options),
                              backend=MockBackend(clock=fake, echo=None), clock=fake, config=config)
    clock = MonotonicClock()
    by_stage: dict[str, list[float]] = {}
    try:
        for text in cases:
            started = clock.now()
            decision = compiler.decide(text)
            by_stage.setdefault(decision.stage, []).append(clock.now() - started)
    finally:
        if server is not None:
            server.close()
    model_name = "model (loopback stand-in)" if server is not None else "model (Ollama)"
    print(f"cascade on {len(cases)} cases of {CASES.relative_to(ROOT)}\n")
    print("| stage | requests answered | median latency | p90 latency |")
    print("|---|---|---|---|")
    for stage, latencies in sorted(by_stage.items(), key=lambda item: -len(item[1])):
        label = "rules (verified reading)" if stage == "rules" else model_name
        print(f"| {label} | {len(latencies)}/{len(cases)} ({100 * len(latencies) / len(cases):.1f}%)"
              f" | {statistics.median(latencies) * 1e3:.2f} ms | {_quantile(latencies, 0.9) * 1e3:.2f} ms |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
