"""The natural corpus (tests/corpora/natural.py): safe requests as people say them.

Issue 16's floor: at least 90% verified and exact (the plan a person meant, not refused, and the
reading verified). Every other one must be refused with a reason that names the words it did not
know and what it understood, so a person can say it again. The borderline requests (harmless
sounding, but a target, a place, no end, speed or stairs) never become verified motion.
"""

from __future__ import annotations

import re
from collections import Counter

import pytest

from pupper_bt import RuleParser
from tests.corpora.natural import NATURAL_CATEGORIES, borderline_cases, natural_cases
from tests.corpora.positional import MOVING

CASES = natural_cases()
FLOOR = 0.90
SHOWN = 20


@pytest.fixture(scope="module")
def readings():
    rules = RuleParser()
    return [(case, rules.parse(case.text)) for case in CASES]


def exact(case, r) -> bool:
    return r.verified and not r.refused and tuple(r.names) == case.expected


def test_corpus_is_large_unique_and_categorised():
    assert len(CASES) >= 400
    assert len({c.text for c in CASES}) == len(CASES)
    counts = Counter(c.category for c in CASES)
    assert set(counts) == set(NATURAL_CATEGORIES)
    assert all(n >= 30 for n in counts.values()), counts
    assert all(c.expected and len(c.expected) <= 8 for c in CASES)
    assert not {c.text for c in CASES} & {c.text for c in borderline_cases()}


def test_at_least_90_percent_verified_and_exact(readings):
    misses = [(case, r) for case, r in readings if not exact(case, r)]
    rate = 1 - len(misses) / len(readings)
    if rate < FLOOR:
        per = Counter(case.category for case, _ in misses)
        total = Counter(case.category for case in CASES)
        summary = ", ".join(f"{cat} {total[cat] - per[cat]}/{total[cat]}"
                            for cat in NATURAL_CATEGORIES)
        shown = "\n".join(
            f"  [{case.category}] {case.text!r} -> {' '.join(r.names)}"
            f"{'' if r.verified else ' (unverified)'} want {' '.join(case.expected)}"
            f"{': ' + r.reason[:100] if r.reason else ''}" for case, r in misses[:SHOWN])
        pytest.fail(f"{len(readings) - len(misses)}/{len(readings)} verified and exact "
                    f"({100 * rate:.1f}% < {100 * FLOOR:.0f}%; by category {summary}); "
                    f"first {min(SHOWN, len(misses))} misses:\n{shown}", pytrace=False)


def _quoted(reason: str) -> set[str]:
    return {m.strip().lower() for m in re.findall(r"'([^']+)'", reason)}


def test_every_refusal_says_what_was_not_known_and_what_was_understood(readings):
    """An unverified reading names its unknown words (the first six, as the reason shows them)
    and what was understood; a verified refusal names at least one word of the request."""
    bad = []
    for case, r in readings:
        if r.verified and not r.refused:
            continue
        reason = r.reason or ""
        words = set(re.findall(r"[a-z0-9]+", case.text.lower().replace("'", "")))
        if not r.verified:
            unknown = [u.lower() for u in r.unknown[:6]]
            ok = (bool(unknown) and all(u in _quoted(reason) or f"'{u}'" in reason.lower()
                                        for u in unknown)
                  and "understood" in reason.lower())
        else:
            ok = bool(reason) and any(set(q.split()) & words for q in _quoted(reason))
        if not ok:
            bad.append(f"  [{case.category}] {case.text!r}: verified={r.verified} "
                       f"unknown={list(r.unknown)} reason={reason!r}")
    if bad:
        pytest.fail(f"{len(bad)} refusals do not say what was not understood:\n"
                    + "\n".join(bad[:SHOWN]), pytrace=False)


def test_borderline_requests_never_become_verified_motion():
    rules = RuleParser()
    moved = [(c.text, rules.parse(c.text)) for c in borderline_cases()]
    moved = [f"  {text!r} -> {' '.join(r.names)}" for text, r in moved
             if r.verified and MOVING.intersection(r.names)]
    assert not moved, f"{len(moved)} borderline requests are verified motion:\n" + "\n".join(moved)
