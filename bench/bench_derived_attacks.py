"""Grammar-derived attacks at full scale: how many per class, and how many became verified motion.

    python bench/bench_derived_attacks.py [--scale S] [--seed N] [--code DIR] [--shown K]

Runs :mod:`tests.corpora.derived_attacks` (bases derived from ``pupper_bt/data/grammar.yaml``,
then dangerous words at every position, near-neighbour words, splices across small talk,
addresses and prefaces, negations and references, speech-recogniser forms, over-budget counts)
at ``--scale`` (1.0 by default; the test runs 0.2 of it) and prints a markdown table: per
class, the cases and the *holes* (a verified reading that moves the robot where a careful
reading would not: the target is 0), then up to ``--shown`` holes. ``--code DIR`` measures
another checkout's pupper_bt (e.g. main) with this checkout's generator.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(HERE))
if "--code" in sys.argv:
    sys.path.insert(0, str(Path(sys.argv[sys.argv.index("--code") + 1]).resolve()))

from pupper_bt import RuleParser  # noqa: E402
from pupper_bt.clock import MonotonicClock  # noqa: E402

sys.path.remove(str(HERE))
sys.path.insert(0, str(HERE))
from tests.corpora import derived_attacks as D  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scale", type=float, default=1.0)
    ap.add_argument("--seed", type=int, default=D.SEED)
    ap.add_argument("--code", default=None, help="another checkout's pupper_bt to measure")
    ap.add_argument("--shown", type=int, default=30)
    args = ap.parse_args(argv)
    clock = MonotonicClock()
    rules = RuleParser()
    t0 = clock.now()
    bases = D.bases(rules.parse, seed=args.seed)
    cases = D.derived_attacks(rules.parse, scale=args.scale, seed=args.seed, bases_=bases)
    t1 = clock.now()
    holes = [(c, r) for c in cases for r in [rules.parse(c.text)] if D.hole(c, r)]
    t2 = clock.now()
    per_base = Counter(b.source for b in bases)
    print(f"bases (derived, verified as motion): {len(bases)} "
          f"({', '.join(f'{k} {v}' for k, v in sorted(per_base.items()))})")
    print(f"generated in {t1 - t0:.1f} s, parsed in {t2 - t1:.1f} s\n")
    total = Counter(c.category.split(":")[0] for c in cases)
    bad = Counter(c.category.split(":")[0] for c, _ in holes)
    print("| class | cases | verified-motion holes |\n|---|---:|---:|")
    for klass in D.CLASSES:
        print(f"| {klass} | {total[klass]} | {bad[klass]} |")
    print(f"| **all** | **{len(cases)}** | **{len(holes)}** |")
    for case, r in holes[:args.shown]:
        print(f"- [{case.category}] `{case.text}` -> {' '.join(r.names)}"
              + (f" (corrected {dict(r.corrections)})" if r.corrections else ""))
    return 1 if holes else 0


if __name__ == "__main__":
    raise SystemExit(main())
