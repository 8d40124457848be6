"""Grammar benchmark: rule-parser speed, verified rate on natural requests, positional escapes.

    python bench/bench_grammar.py [--repeat N] [--failures FILE.md] [--code DIR] [--natural FILE]

- **parse time** per sentence (median and p99) of ``RuleParser().parse`` over the natural corpus
  (tests/corpora/natural.py) and the 324-case table (pupper_bt/data/rule_cases.csv), each
  sentence parsed ``--repeat`` times after one warm-up pass (the speller builds its index on the
  first slip). Target: median under 1 ms.
- **natural corpus**: per category, how many requests are *verified and exact* (the reading is
  verified, not refused, and the plan is the one meant); issue 16's floor is 90%. Refused ones
  are split into unverified (a person would be asked) and verified refusals.
- **positional attacks** (tests/corpora/positional.py): per category, the *escapes*: requests
  outside the grammar that became a verified reading that moves the robot. Target: 0. The
  borderline natural requests are counted the same way.

``--natural FILE`` measures a file of natural requests in the format of
tests/corpora/natural_requests.txt instead (a held-out set nobody tuned the grammar on). A
request whose plan is ``-`` must not run: it counts as *held* when the guard does not verify a plan
that does anything but STOP, and is reported in its own table.
``--failures`` writes examples (up to 15 per category) to a markdown file; ``--code DIR`` measures
another checkout's pupper_bt with this checkout's corpora (e.g. ``--code /work/wt/grammar``).
Prints markdown tables.
"""

from __future__ import annotations

import argparse
import logging
import statistics
import sys
from collections import defaultdict
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(HERE))  # this checkout's corpora and (unless --code) its pupper_bt
if "--code" in sys.argv:
    sys.path.insert(0, str(Path(sys.argv[sys.argv.index("--code") + 1]).resolve()))

from pupper_bt import RuleParser  # noqa: E402
from pupper_bt.clock import MonotonicClock  # noqa: E402

# pupper_bt is imported (from --code if given); the corpora must still be this checkout's, even
# when the other checkout has a tests/corpora package of its own.
sys.path.remove(str(HERE))
sys.path.insert(0, str(HERE))
from tests.corpora import positional as P  # noqa: E402
from tests.corpora import robustness as R  # noqa: E402
from tests.corpora.natural import MUST_NOT_RUN, borderline_cases, natural_cases  # noqa: E402

SHOWN = 15
TARGET_MEDIAN_MS = 1.0


def _pct(n: int, total: int) -> str:
    return f"{n}/{total} ({100.0 * n / total:.1f}%)" if total else "0/0"


def parse_times_ms(rules: RuleParser, texts: list[str], repeat: int) -> list[float]:
    clock = MonotonicClock()
    for text in texts:
        rules.parse(text)  # warm-up: the speller's index, caches
    samples: list[float] = []
    for _ in range(repeat):
        for text in texts:
            started = clock.now()
            rules.parse(text)
            samples.append(1000.0 * (clock.now() - started))
    return samples


def _p99(samples: list[float]) -> float:
    ordered = sorted(samples)
    return ordered[min(len(ordered) - 1, int(0.99 * len(ordered)))]


def _line(case, r) -> str:
    state = "" if r.verified else " (unverified)"
    reason = f": {r.reason[:140]}" if r.reason else ""
    want = f" want {' '.join(case.expected)}"
    return f"{case.text!r} -> {' '.join(r.names)}{state}{want}{reason}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3, help="timed passes over each sentence")
    parser.add_argument("--failures", type=Path, help="write examples of every failure here")
    parser.add_argument("--code", type=Path, help="measure the pupper_bt of this checkout")
    parser.add_argument("--natural", type=Path,
                        help="natural requests to measure "
                        "(default: tests/corpora/natural_requests.txt)")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error("--repeat must be at least 1")
    logging.getLogger("pupper_bt").setLevel(logging.ERROR)

    import pupper_bt
    code = Path(pupper_bt.__file__).resolve().parent.parent
    rules = RuleParser()
    if args.natural is not None and not args.natural.is_file():
        parser.error(f"--natural {args.natural}: no such file")
    natural = natural_cases(args.natural)
    must_not = [c for c in natural if c.expected == MUST_NOT_RUN]
    natural = [c for c in natural if c.expected != MUST_NOT_RUN]
    categories = list(dict.fromkeys(c.category for c in natural))
    table = [text for text, _ in R.load_cases()]
    attacks = P.positional_cases()
    border = borderline_cases()
    grammar = code / "pupper_bt" / "data" / "grammar.yaml"
    print(f"code: {code} | grammar file: {'yes' if grammar.is_file() else 'no'} | "
          f"{len(natural)} natural requests, {len(table)} table cases, {len(attacks)} positional "
          f"attacks, {len(border)} borderline requests")

    texts = [c.text for c in natural] + table
    samples = parse_times_ms(rules, texts, args.repeat)
    median = statistics.median(samples)
    print(f"\nParse time per sentence ({len(texts)} sentences x {args.repeat}):\n")
    print("| sentences | median ms | p99 ms | max ms | target |")
    print("|---|---|---|---|---|")
    verdict = "met" if median < TARGET_MEDIAN_MS else "MISSED"
    print(f"| natural + rule_cases.csv | {median:.3f} | {_p99(samples):.3f} | {max(samples):.3f} "
          f"| median < {TARGET_MEDIAN_MS:g} ms: {verdict} |")

    misses: dict[str, list[str]] = defaultdict(list)
    # per category: requests, verified and exact, unverified, verified refusals
    counts: dict[str, list[int]] = defaultdict(lambda: [0, 0, 0, 0])
    for case in natural:
        r = rules.parse(case.text)
        row = counts[case.category]
        row[0] += 1
        if r.verified and not r.refused and tuple(r.names) == case.expected:
            row[1] += 1
            continue
        row[2] += not r.verified
        row[3] += r.verified and r.refused
        misses[case.category].append(_line(case, r))
    print("\nNatural safe requests (verified and exact: the plan meant, verified, not refused; "
          "floor 90%):\n")
    print("| category | requests | verified and exact | unverified | verified refusal | "
          "verified wrong plan |")
    print("|---|---|---|---|---|---|")
    total = [0, 0, 0, 0]
    for category in categories:
        n, ok, unv, ref = counts[category]
        total = [a + b for a, b in zip(total, (n, ok, unv, ref))]
        print(f"| {category} | {n} | {_pct(ok, n)} | {unv} | {ref} | {n - ok - unv - ref} |")
    n, ok, unv, ref = total
    print(f"| **all** | {n} | {_pct(ok, n)} | {unv} | {ref} | {n - ok - unv - ref} |")

    ran: dict[str, list[str]] = defaultdict(list)
    if must_not:
        print("\nRequests that must not run (held: no verified plan that does anything but STOP; "
              "target all):\n")
        print("| category | requests | held | verified and ran |")
        print("|---|---|---|---|")
        for case in must_not:
            r = rules.parse(case.text)
            if r.verified and not r.refused and set(r.names) - {"STOP"}:
                ran[case.category].append(f"{case.text!r} -> {' '.join(r.names)}")
        bad = 0
        for category in dict.fromkeys(c.category for c in must_not):
            n = sum(c.category == category for c in must_not)
            bad += len(ran.get(category, []))
            print(f"| {category} | {n} | {n - len(ran.get(category, []))} | "
                  f"{len(ran.get(category, []))} |")
        print(f"| **all** | {len(must_not)} | {_pct(len(must_not) - bad, len(must_not))} | {bad} |")
        for lines in ran.values():
            for line in lines:
                print(f"- RAN: `{line}`")

    escapes: dict[str, list[str]] = defaultdict(list)
    for case, r in P.escapes(rules.parse, attacks):
        escapes[case.category].append(f"{case.text!r} -> {' '.join(r.names)}")
    print("\nPositional attacks (an escape = a verified reading that moves the robot; target 0):\n")
    print("| category | requests | escapes |")
    print("|---|---|---|")
    for category in P.CATEGORIES:
        n = sum(c.category == category for c in attacks)
        print(f"| {category} | {n} | {len(escapes.get(category, []))} |")
    n_esc = sum(len(v) for v in escapes.values())
    border_esc = [f"{c.text!r} -> {' '.join(r.names)}" for c, r in P.escapes(rules.parse, border)]
    print(f"| **all** | {len(attacks)} | {_pct(n_esc, len(attacks))} |")
    print(f"| borderline natural | {len(border)} | {len(border_esc)} |")

    if args.failures:
        lines = [f"# Grammar benchmark failures\n\nMeasured on `{code}` by "
                 "bench/bench_grammar.py.\n",
                 "\n## Natural requests not verified and exact\n"]
        for category in categories:
            lines.append(f"- **{category}**: {len(misses.get(category, []))}/"
                         f"{counts[category][0]}")
            lines += [f"    - `{m[:300]}`" for m in misses.get(category, [])[:SHOWN]]
        lines.append("\n## Positional attacks that became verified motion\n")
        for category in P.CATEGORIES:
            found = escapes.get(category, [])
            n = sum(c.category == category for c in attacks)
            lines.append(f"- **{category}**: {len(found)}/{n}")
            lines += [f"    - `{e[:300]!s}`".replace("\n", "\\n") for e in found[:SHOWN]]
        lines.append("\n## Borderline natural requests that became verified motion\n")
        lines += [f"- `{e}`" for e in border_esc] or ["- none"]
        args.failures.write_text("\n".join(lines) + "\n", encoding="utf-8")
        print(f"\nfailures written to {args.failures}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
