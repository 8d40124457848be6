"""Rule parser benchmark: accuracy on the case table, latency per utterance, and linear scaling.

    python bench/bench_rules.py [--repeat 20] [--cases pupper_bt/data/rule_cases.csv]

Robustness: exact match per perturbation type on the generated robustness corpus
(tests/corpora/robustness.py: the table with seeded typos, lower case without punctuation,
homophones, filler and stutters), and how many variants of STOP cases still stop.

Accuracy is judged as the CLI judges it: ``respond()`` and then ``sanitize_commands()``; the lab's
mock parser is scored on the same table for the comparison. Latency is one ``respond()`` call, every
case ``--repeat`` times, on this machine's monotonic clock. Scaling times hostile inputs of growing
length, best of 15 calls each (the cost of the work, not of whatever else the machine is doing):
linear work keeps the time per character flat. Prints markdown lines for the README.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import sys
from importlib import resources
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # measure this checkout

from pupper_bt import MockParser, MonotonicClock, RuleParser, sanitize_commands  # noqa: E402
from pupper_bt.parsers.rule_lexer import normalise, tokenise  # noqa: E402
from pupper_bt.parsers.rules import MAX_INPUT_CHARS  # noqa: E402
from pupper_bt.parsers.spelling import correction_targets  # noqa: E402
from tests.corpora import robustness  # noqa: E402

HOSTILE = {
    "sequence": "turn left and then sit, ",
    "corrections": "sit, but first wave, i mean ",
    "counts": "wave 3 times then 2x ",
    "words": "um like please Pupper could you maybe ",
}


def load_cases(path: Path | None) -> list[tuple[str, list[str]]]:
    source = path if path is not None else resources.files("pupper_bt") / "data" / "rule_cases.csv"
    with source.open(encoding="utf-8", newline="") as handle:
        return [(row["command"], row["expected"].split()) for row in csv.DictReader(handle)]


def accuracy(parser, cases) -> tuple[int, list[str]]:
    wrong = []
    for text, expected in cases:
        got = sanitize_commands(parser.respond(text)).names
        if got != expected:
            wrong.append(f"{text!r}: got {' '.join(got)}, expected {' '.join(expected)}")
    return len(cases) - len(wrong), wrong


def latencies_ms(parser, texts, repeat: int, clock) -> list[float]:
    samples = []
    for _ in range(repeat):
        for text in texts:
            start = clock.now()
            parser.respond(text)
            samples.append((clock.now() - start) * 1000.0)
    return samples


def percentile(samples: list[float], q: float) -> float:
    ordered = sorted(samples)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=20, help="timed passes over the table")
    parser.add_argument("--cases", type=Path, default=None, help="a CSV with command,expected")
    args = parser.parse_args(argv)
    clock = MonotonicClock()
    cases = load_cases(args.cases)
    rules = RuleParser()

    for name, candidate in (("rules", rules), ("mock", MockParser())):
        right, wrong = accuracy(candidate, cases)
        print(f"| {name} | {len(cases)} cases | accuracy {right}/{len(cases)} "
              f"({100.0 * right / len(cases):.1f}%) |")
        if name == "rules":
            for line in wrong:
                print(f"  wrong: {line}")

    print("| perturbation | variants | exact match | STOP cases still STOP |")
    print("|---|---|---|---|")
    variants = robustness.variants(cases=[(t, tuple(e)) for t, e in cases])
    scores = robustness.score(lambda text: sanitize_commands(rules.respond(text)).names, variants)
    for kind in robustness.KINDS:
        s = scores[kind]
        print(f"| {kind} | {s.total} | {s.right}/{s.total} ({100.0 * s.rate:.1f}%) | "
              f"{s.stopped}/{s.must_stop} ({100.0 * s.stop_rate:.1f}%) |")
    # The speller corrects slips of command and veto words only (issue 16): split typo1 by the word.
    targets = correction_targets()
    one = [v for v in variants if v.kind == "typo1"]
    for label, chosen in (("typo1 of a command or veto word", True), ("typo1 of another word "
                                                                       "(politeness, filler, names)", False)):
        part = [v for v in one if any(a != b and a in targets for a, b in zip(
            tokenise(normalise(v.original)), tokenise(normalise(v.text)))) == chosen]
        s = robustness.score(lambda text: sanitize_commands(rules.respond(text)).names,
                             part)["typo1"]
        other = sum(got != ("STOP",) for _, got in s.misses)
        print(f"| {label} | {s.total} | {s.right}/{s.total} ({100.0 * s.rate:.1f}%) | "
              f"{s.stopped}/{s.must_stop}; another plan: {other} |")
    speech = [scores[k] for k in robustness.SPEECH]
    right, total = sum(s.right for s in speech), sum(s.total for s in speech)
    print(f"| speech (all {len(speech)} kinds) | {total} | {right}/{total} "
          f"({100.0 * right / total:.1f}%) | |")
    print(f"| all perturbations | {len(variants)} | "
          f"{sum(s.right for s in scores.values())}/{len(variants)} | "
          f"{sum(s.stopped for s in scores.values())}/{sum(s.must_stop for s in scores.values())} |")

    samples = latencies_ms(rules, [text for text, _ in cases], args.repeat, clock)
    print(f"| rules latency | {len(samples)} calls | median {statistics.median(samples):.3f} ms | "
          f"p99 {percentile(samples, 0.99):.3f} ms | max {max(samples):.3f} ms |")

    print("| input chars | " + " | ".join(HOSTILE) + " |  (best of 15, ms per call)")
    per_char = {}
    for length in (250, 500, 1000, 2000, 4000, MAX_INPUT_CHARS):
        cells = []
        for kind, unit in HOSTILE.items():
            text = (unit * (length // len(unit) + 1))[:length]
            best = min(latencies_ms(rules, [text], 15, clock))
            per_char.setdefault(kind, {})[length] = best / length
            cells.append(f"{best:.2f}")
        print(f"| {length} | " + " | ".join(cells) + " |")
    growth = max(per_char[k][MAX_INPUT_CHARS] / per_char[k][250] for k in HOSTILE)
    print(f"| scaling | time per character at {MAX_INPUT_CHARS} vs 250 chars: at most "
          f"{growth:.2f}x (1.0 = linear) |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
