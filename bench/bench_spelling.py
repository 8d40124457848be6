"""Spelling-correction benchmark: symspellpy against rapidfuzz under the same rules.

    python bench/bench_spelling.py [--sample 3000] [--seed 7]

Both libraries answer the same question (every vocabulary word at the smallest Damerau/OSA distance
within the limit) for :class:`pupper_bt.parsers.spelling.SpellCorrector`, so their accuracy must
agree; what differs is speed, start-up cost and what they bring along. Measured on:

- **typos**: every single slip (adjacent swap, dropped letter, doubled letter, neighbouring QWERTY
  key; tests/spelling_typos.py) of every vocabulary word of 4+ letters, minus those that are
  vocabulary words themselves;
  and a seeded sample of two-slip typos of words of 7+ letters. *right* = corrected to the word
  typed at or one that means the same to the parser (``vocabulary_meanings``: "waved" for
  "waves"), *wrong* = corrected to a word that means something else, *unknown* = left alone
  (real word, tie, too far).
- **real English words** not in the vocabulary, from Debian's wamerican list (independent of the
  symspellpy dictionary the corrector uses): every correction of one is a false correction.
- the threshold of "real word" (a count in symspellpy's dictionary), swept, on both measures.
- **real words inside a request**: every wamerican word W (3+ letters, not ours) in "trot forward W"
  through the whole rule parser, the speller and the reading by context: a W the record shows as
  corrected is a real word read as another, and a verified one moved the robot for it.

Latency is one ``correct()`` on a token not seen before (no cache), on this machine's monotonic
clock: a typo (which needs the index) or a real word that is not ours (which stops at the real-word
check); a vocabulary word is one set look-up. Build is the index over the vocabulary (the English
word list already read); import is ``python -X importtime`` of the library in a fresh interpreter.
Prints markdown lines for the README.
"""

from __future__ import annotations

import argparse
import functools
import os
import importlib.util
import random
import statistics
import subprocess
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # measure this checkout

from pupper_bt.clock import MonotonicClock  # noqa: E402
from pupper_bt.parsers import spelling as S  # noqa: E402
from tests.spelling_typos import KINDS, two_slip_cases, typo_cases  # noqa: E402

WAMERICAN = Path("/usr/share/dict/american-english")


class RapidFuzzIndex:
    """:class:`~pupper_bt.parsers.spelling.NearestWords` by rapidfuzz's OSA distance over the
    vocabulary words of a compatible length (the comparison, not the shipped choice)."""

    def __init__(self, words, *, limit: int = 2):
        from rapidfuzz import process
        from rapidfuzz.distance import OSA

        self._extract, self._scorer = process.extract, OSA.distance
        by_length: dict[int, list[str]] = {}
        for word in words:
            by_length.setdefault(len(word), []).append(word)
        longest = max(by_length, default=0)
        self._near = {(n, k): [w for m in range(n - k, n + k + 1) for w in by_length.get(m, ())]
                      for n in range(longest + limit + 1) for k in range(limit + 1)}

    def nearest(self, token: str, limit: int) -> tuple[str, ...]:
        choices = self._near.get((len(token), limit), ())
        found = self._extract(token, choices, scorer=self._scorer, score_cutoff=limit, limit=None)
        if not found:
            return ()
        best = min(distance for _, distance, _ in found)
        return tuple(sorted(word for word, distance, _ in found if distance == best))


LIBRARIES = {"symspellpy": S.SymSpellIndex, "rapidfuzz": RapidFuzzIndex}


def typo_set(vocab: frozenset[str], sample: int, rng: random.Random) -> list[tuple[str, str, str]]:
    """(kind, typo, intended word): all single slips, and ``sample`` two-slip typos (7+ letters)."""
    return typo_cases(vocab) + two_slip_cases(vocab, sample, rng)


def real_words(vocab: frozenset[str]) -> list[str]:
    if not WAMERICAN.exists():
        return []
    words = WAMERICAN.read_text(encoding="utf-8").split()
    return sorted({w for w in words if w.isascii() and w.isalpha() and w.islower()
                   and len(w) >= S.MIN_CORRECTED_LENGTH and w not in vocab})


MEANINGS = S.vocabulary_meanings()


def same(got: str, word: str) -> bool:
    """The word meant, or one that means the same to the parser ("waved" for "waves")."""
    return got == word or (got in MEANINGS and MEANINGS[got] == MEANINGS.get(word))


def tally(decisions, cases) -> dict[str, Counter]:
    """Outcomes by typo kind (and over all single slips) from one decision per case."""
    by_kind: dict[str, Counter] = {"all single": Counter()}
    for got, (kind, _, word) in zip(decisions, cases):
        outcome = "unknown" if got is None else "right" if same(got, word) else "wrong"
        by_kind.setdefault(kind, Counter())[outcome] += 1
        if kind in KINDS:
            by_kind["all single"][outcome] += 1
    return by_kind


def pct(part: int, whole: int) -> str:
    return f"{100.0 * part / whole:.1f}%" if whole else "n/a"


def latency_us(make, tokens, clock, passes: int = 3) -> list[float]:
    """µs per ``correct()`` of each token, from the fastest of ``passes`` passes, each on a fresh,
    warmed corrector: the tokens are distinct, so no call is a cache hit, and the best pass is the
    cost of the work rather than of whatever else the machine is doing."""
    best: list[float] = []
    for _ in range(passes):
        corrector, samples = make().warm(), []
        for token in tokens:
            start = clock.now()
            corrector.correct(token)
            samples.append((clock.now() - start) * 1e6)
        if not best or sum(samples) < sum(best):
            best = samples
    return best


def import_ms(module: str, runs: int = 3) -> float:
    """Cumulative import time of ``module`` in a fresh interpreter (``-X importtime``), in ms,
    the best of ``runs``; its parent package is imported first and not counted."""
    return min(_import_once(module) for _ in range(runs))


def _import_once(module: str) -> float:
    parent = module.rpartition(".")[0]
    code = f"import {parent}; import {module}" if parent else f"import {module}"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    run = subprocess.run([sys.executable, "-X", "importtime", "-c", code],
                         capture_output=True, text=True, check=True, env=env)
    for line in run.stderr.splitlines():
        parts = [p.strip() for p in line.split("|")]
        if len(parts) == 3 and parts[2] == module:
            return int(parts[1]) / 1000.0
    raise RuntimeError(f"no import time for {module}")


def in_request(rng: random.Random) -> None:
    """Real English words read as another word inside a request, by the whole rule parser."""
    from pupper_bt.parsers.rules import RuleParser

    if not WAMERICAN.exists():
        print("\nreal words inside a request: skipped (apt-get install wamerican)")
        return
    vocab = S.vocabulary_words()
    words = sorted({w for w in WAMERICAN.read_text(encoding="utf-8").split()
                    if w.isascii() and w.isalpha() and w.islower() and len(w) >= 3
                    and w not in vocab})
    parser, changed = RuleParser(), []
    for word in words:
        result = parser.parse(f"trot forward {word}")
        fixed = dict(result.corrections).get(word)
        if fixed is not None:
            changed.append((word, fixed, result.verified))
    verified = [f"{w}->{f}" for w, f, v in changed if v]
    print(f"\nreal words read as another inside 'trot forward W' (every wamerican word of 3+ "
          f"letters not ours): {len(changed)} of {len(words)} ({pct(len(changed), len(words))}), "
          f"{len(verified)} of them verified" + (", e.g. " + ", ".join(
              rng.sample(verified, min(10, len(verified)))) if verified else ""))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sample", type=int, default=3000, help="two-slip typos to generate")
    ap.add_argument("--sweep", type=int, default=8000,
                    help="typos and real words (each) tried at every real-word threshold")
    ap.add_argument("--seed", type=int, default=7)
    args = ap.parse_args(argv)
    clock, rng = MonotonicClock(), random.Random(args.seed)
    vocab, sensitive = S.vocabulary_words(), S.vocabulary_sensitive()
    targets = S.correction_targets()
    shipped_corrector = functools.partial(S.SpellCorrector, vocab, meaning=S.vocabulary_meanings(),
                                          sensitive=sensitive, targets=targets,
                                          phrases=S.command_phrases())  # as vocabulary_corrector()
    every_case = typo_set(vocab, args.sample, rng)
    # The corrector is measured on slips of the words it corrects toward; slips of the others
    # (politeness, filler, manners) must stay unknown, counted apart.
    cases = [case for case in every_case if case[2] in targets]
    others = [case for case in every_case if case[2] not in targets]
    english = real_words(vocab)
    start = clock.now()
    real = S.english_words()
    load_ms = (clock.now() - start) * 1000.0
    module_ms = import_ms("pupper_bt.parsers.spelling")
    print(f"vocabulary: {len(vocab)} words, {sum(len(w) >= 4 for w in vocab)} of 4+ letters; "
          f"typos: {len(cases)}; real English words not ours (wamerican): "
          f"{len(english) or 'skipped: apt-get install wamerican'}; correction targets: "
          f"{len(targets)} (typos of other words: {len(others)}); real words for the corrector "
          f"(symspellpy dictionary, count >= {S.REAL_WORD_MIN_COUNT:,}): {len(real)}, read once "
          f"per process on first use in {load_ms:.0f} ms; importing pupper_bt.parsers.spelling "
          f"takes {module_ms:.1f} ms (it imports neither library)")

    decisions: dict[str, list] = {}
    print("\n| library | single typos right | wrong | unknown | two slips right | wrong | "
          "false corrections of real words | µs/typo median | p99 | µs/real word median | "
          "index build ms | import ms |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, make in LIBRARIES.items():
        if importlib.util.find_spec(name) is None:
            print(f"| {name} | not installed: pip install -e '.[bench]' |")
            continue
        build_ms = float("inf")
        for _ in range(3):  # the best of three builds (the English word list is already read)
            start = clock.now()
            corrector = shipped_corrector(index=make).warm()
            build_ms = min(build_ms, (clock.now() - start) * 1000.0)
        typos = list(dict.fromkeys(t for _, t, _ in cases))
        fresh = functools.partial(shipped_corrector, index=make)
        times = sorted(latency_us(fresh, rng.sample(typos, min(10000, len(typos))), clock))
        word_times = latency_us(fresh, rng.sample(english, min(5000, len(english))), clock)
        decisions[name] = [corrector.correct(t) for _, t, _ in cases]
        counts = tally(decisions[name], cases)
        single, two = counts["all single"], counts.get("two slips", Counter())
        n1, n2 = sum(single.values()), sum(two.values())
        false = sum(corrector.correct(w) is not None for w in english)
        print(f"| {name} | {pct(single['right'], n1)} | {pct(single['wrong'], n1)} | "
              f"{pct(single['unknown'], n1)} | {pct(two['right'], n2)} | {pct(two['wrong'], n2)} "
              f"| {false} of {len(english)} ({pct(false, len(english))}) | "
              f"{statistics.median(times):.1f} | {times[int(len(times) * 0.99)]:.1f} | "
              f"{statistics.median(word_times or [0.0]):.1f} | {build_ms:.1f} | "
              f"{import_ms(name):.1f} |")
    if len(decisions) == 2:
        differ = sum(a != b for a, b in zip(*decisions.values()))
        print(f"\nthe two libraries decide differently on {differ} of {len(cases)} typos")
    corrector = shipped_corrector()
    pulled = [f"{t}->{g} (meant {w})" for _, t, w in others if (g := corrector.correct(t))]
    print(f"\nslips of words that are not targets (politeness, filler, manners, names): "
          f"{len(others)}, corrected onto a command word: {len(pulled)} "
          f"({pct(len(pulled), len(others))})" + (", e.g. " + ", ".join(
              rng.sample(pulled, min(6, len(pulled)))) if pulled else ""))

    shipped = decisions["symspellpy"]
    print("\n| typo kind | cases | right | wrong | unknown |")
    print("|---|---|---|---|---|")
    for kind, counts in tally(shipped, cases).items():
        total = sum(counts.values())
        print(f"| {kind} | {total} | {pct(counts['right'], total)} | "
              f"{pct(counts['wrong'], total)} | {pct(counts['unknown'], total)} |")
    why = Counter("3 letters or fewer" if len(typo) < 4 else "real word" if typo in real
                  else "tie or too far" for got, (_, typo, _) in zip(shipped, cases) if got is None)
    print("left unknown because: " + ", ".join(f"{k} {v}" for k, v in why.most_common()))
    wrong = [f"{typo}->{got} (meant {word})" for got, (_, typo, word) in zip(shipped, cases)
             if got is not None and not same(got, word)]
    print("wrong corrections, e.g.: " + ", ".join(rng.sample(wrong, min(8, len(wrong)))))

    single = [c for c in cases if c[0] in KINDS]
    print("\n| ties (single typos) | right | wrong | wrong toward a safe word from a sensitive one |")
    print("|---|---|---|---|")
    for label, variant in (("every tie left unknown", shipped_corrector(break_ties=False,
                                                                          meaning={}, sensitive=())),
                           ("typo cost only", shipped_corrector(meaning={}, sensitive=())),
                           ("typo cost, same meaning, sensitive margin (shipped)",
                            shipped_corrector())):
        got = [variant.correct(t) for _, t, _ in single]
        counts = tally(got, single)["all single"]
        unsafe = sum(g is not None and not same(g, w) and w in sensitive and g not in sensitive
                     for g, (_, _, w) in zip(got, single))
        print(f"| {label} | {pct(counts['right'], len(single))} | "
              f"{pct(counts['wrong'], len(single))} | {unsafe} |")

    typo_sample = rng.sample(single, min(args.sweep, len(single)))
    word_sample = rng.sample(english, min(args.sweep, len(english)))
    print(f"\n| real-word threshold (count; sample of {len(typo_sample)} single typos and "
          f"{len(word_sample)} real words) | real words | typos right | wrong | "
          "real words falsely corrected |")
    print("|---|---|---|---|---|")
    for threshold in (None, 0, 100_000, 300_000, 1_000_000, 3_000_000, 10_000_000):
        words = () if threshold is None else S.english_words(threshold)
        swept = shipped_corrector(real_words=words)
        counts = tally([swept.correct(t) for _, t, _ in typo_sample], typo_sample)["all single"]
        false = sum(swept.correct(w) is not None for w in word_sample)
        label = "no real-word check" if threshold is None else f"{threshold:,}"
        print(f"| {label} | {len(words)} | {pct(counts['right'], len(typo_sample))} | "
              f"{pct(counts['wrong'], len(typo_sample))} | {pct(false, len(word_sample))} |")
    corrector = shipped_corrector()
    falsely = [w for w in english if corrector.correct(w) is not None]
    if falsely:
        print("real words corrected at the shipped threshold, e.g.: " + ", ".join(
            f"{w}->{corrector.correct(w)}" for w in rng.sample(falsely, min(10, len(falsely)))))

    in_request(rng)

    ours = sorted(w for w in vocab if len(w) >= 4 and w.isalpha())
    for label, words in (("a real English word (symspellpy dictionary)", real),
                         (f"one of the {len(S.english_words(1_000_000)):,} commonest "
                          "(count >= 1,000,000)", S.english_words(1_000_000)),
                         ("a wamerican word", english)):
        index = S.SymSpellIndex(set(words) - vocab, limit=1)
        near = {w: found for w in ours if (found := index.nearest(w, 1))}
        examples = ", ".join(f"{w}~{found[0]}" for w, found in
                             list(near.items())[:: max(1, len(near) // 10)][:10])
        print(f"\nvocabulary words of 4+ letters one edit from {label} that is not ours: "
              f"{len(near)} of {len(ours)} ({pct(len(near), len(ours))}), e.g. {examples}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
