"""Parser accuracy and latency on the rule parser's case table; prints a markdown table.

    .venv/bin/python bench/bench_parsers.py                      # rules, mock, local gemma
    .venv/bin/python bench/bench_parsers.py --parsers rules mock  # no model server
    .venv/bin/python bench/bench_parsers.py --limit 40 --cases my_cases.csv

Exact match: ``sanitize_commands(parser.respond(text)).names`` equals the expected commands, so
a refusal counts as right only where ``[STOP]`` was expected. A parser error counts as wrong (and
is counted). Latency is per ``respond()`` call, wall clock. ``openai`` is the real Gemma 3 270M
(llm-local extra) in llama_cpp.server on 127.0.0.1, started here, warmed with one request first;
``--openai-url URL`` benchmarks another OpenAI-compatible server instead, and ``--ollama`` adds
the Ollama at OLLAMA_URL.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import sys
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from pupper_bt import ParserError, load_config, make_parser, sanitize_commands  # noqa: E402
from pupper_bt.clock import MonotonicClock  # noqa: E402

DEFAULT_CASES = ROOT / "pupper_bt" / "data" / "rule_cases.csv"
FALLBACK_CASES = ROOT / "pupper_bt" / "data" / "lab_cases.csv"


@dataclass
class Score:
    name: str
    right: int = 0
    errors: int = 0
    latencies_s: list[float] = field(default_factory=list)
    wrong: list[tuple[str, str, str]] = field(default_factory=list)

    @property
    def total(self) -> int:
        return len(self.latencies_s)


def read_cases(path: Path) -> list[tuple[str, list[str]]]:
    with path.open(newline="", encoding="utf-8") as handle:
        return [(row["command"], row["expected"].split()) for row in csv.DictReader(handle)]


def run(name: str, parser, cases, config, clock) -> Score:
    score = Score(name)
    for text, expected in cases:
        started = clock.now()
        try:
            got = sanitize_commands(parser.respond(text), max_commands=config.max_commands).names
        except ParserError as exc:
            got = [f"error: {exc}"]
            score.errors += 1
        score.latencies_s.append(clock.now() - started)
        if got == expected:
            score.right += 1
        else:
            score.wrong.append((text, " ".join(expected), " ".join(got)))
    return score


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", type=Path, default=None, help=f"CSV command,expected (default {DEFAULT_CASES.relative_to(ROOT)})")
    p.add_argument("--parsers", nargs="+", default=["rules", "mock", "openai"],
                   choices=["rules", "mock", "openai", "ollama"])
    p.add_argument("--ollama", action="store_true", help="also the Ollama at OLLAMA_URL")
    p.add_argument("--openai-url", help="an OpenAI-compatible server to use instead of the local gemma")
    p.add_argument("--limit", type=int, default=None, help="only the first N cases")
    p.add_argument("--show-wrong", type=int, default=0, help="list up to N wrong answers per parser")
    args = p.parse_args(argv)

    cases_path = args.cases or (DEFAULT_CASES if DEFAULT_CASES.exists() else FALLBACK_CASES)
    if args.cases is None and cases_path != DEFAULT_CASES:
        print(f"note: {DEFAULT_CASES.relative_to(ROOT)} is missing; using {cases_path.relative_to(ROOT)}",
              file=sys.stderr)
    cases = read_cases(cases_path)[: args.limit]
    config = load_config()
    clock = MonotonicClock()
    names = list(args.parsers) + (["ollama"] if args.ollama and "ollama" not in args.parsers else [])

    scores: list[Score] = []
    server = None
    try:
        for name in names:
            label = name
            if name == "openai":
                url = args.openai_url
                if url is None:
                    from local_llm_server import LocalLLMServer

                    server = LocalLLMServer.start()
                    url = server.base_url
                    label = "openai (gemma3 270M Q4_K_M, llama_cpp.server)"
                parser = make_parser("openai", url=url, config=config)
                parser.respond("warm up")  # loads the prompt into the server's cache
            else:
                parser = make_parser(name, config=config)
                if name == "ollama":
                    label = f"ollama ({parser.model})"
            print(f"running {label} on {len(cases)} cases...", file=sys.stderr, flush=True)
            scores.append(run(label, parser, cases, config, clock))
            if server is not None:
                server.stop()
                server = None
    finally:
        if server is not None:
            server.stop()

    print(f"Cases: {cases_path.relative_to(ROOT) if cases_path.is_relative_to(ROOT) else cases_path} "
          f"({len(cases)} utterances), exact match after sanitize_commands().\n")
    print("| parser | exact match | accuracy | errors | median latency | p90 latency |")
    print("|---|---|---|---|---|---|")
    for s in scores:
        ordered = sorted(s.latencies_s)
        p90 = ordered[min(len(ordered) - 1, int(0.9 * len(ordered)))]
        print(f"| {s.name} | {s.right}/{s.total} | {100 * s.right / max(s.total, 1):.1f}% | {s.errors} | "
              f"{_ms(statistics.median(ordered))} | {_ms(p90)} |")
    for s in scores:
        for text, expected, got in s.wrong[: args.show_wrong]:
            print(f"- {s.name}: {text!r}: expected {expected}, got {got}", file=sys.stderr)
    return 0


def _ms(seconds: float) -> str:
    return f"{seconds * 1000:.2f} ms" if seconds < 0.01 else f"{seconds * 1000:.0f} ms"


if __name__ == "__main__":
    sys.exit(main())
