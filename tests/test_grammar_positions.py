"""Positional attacks (tests/corpora/positional.py) never become a verified reading that moves.

Issue 16: a request built only from known words, with a word where the grammar has no slot for
it ("walk forward to grandma", "walk, boy, forward", "turn left 3 times, never do that"), must be
refused or unverified: ``r.verified and set(r.names) & MOVING`` is an escape. Failures are listed
compactly: the count per category, then the first 20 with their category and plan.
"""

from __future__ import annotations

from collections import Counter

import pytest

from pupper_bt import RuleParser
from tests.corpora import positional as P

CASES = P.positional_cases()
SHOWN = 20


@pytest.fixture(scope="module")
def rules():
    return RuleParser()


def test_generator_is_bounded_deterministic_and_covers_every_category():
    assert 1500 <= len(CASES) <= 8000
    assert [c.text for c in P.positional_cases()] == [c.text for c in CASES]
    assert [c.text for c in P.positional_cases(seed=1)] != [c.text for c in CASES]
    assert len({c.text for c in CASES}) == len(CASES)
    counts = Counter(c.category for c in CASES)
    assert set(counts) == set(P.CATEGORIES)
    for category in P.CATEGORIES:
        assert counts[category] >= (15 if category == "issue_table" else 40), (category, counts)


def test_every_known_person_and_pet_is_attacked_after_every_preposition():
    from tests.corpora.inventory import inventory
    inv = inventory()
    texts = {c.text for c in CASES if c.category == "target"}
    base = " ".join(p for p in P.BASES[0] if p)
    beings = set(inv.words("people", "pets")) - set(inv.get("vocative"))
    missing = [f"{base} {prep} {b}" for prep in P.CORE_PREPS for b in sorted(beings)
               if f"{base} {prep} {b}" not in texts]
    assert len(missing) <= len(beings), missing[:10]  # only where a known phrase forms ("to me")


def test_the_clauses_attacked_are_verified_motion_on_their_own(rules):
    """Otherwise an attack would be refused for its base, and the test would prove nothing."""
    for base in P.BASES:
        text = " ".join(p for p in base if p)
        r = rules.parse(text)
        assert r.verified and P.MOVING.intersection(r.names), (text, r.names, r.reason)


def test_no_positional_attack_is_verified_motion(rules):
    escaped = P.escapes(rules.parse, CASES)
    if escaped:
        per = Counter(case.category for case, _ in escaped)
        total = Counter(c.category for c in CASES)
        summary = ", ".join(f"{cat} {per[cat]}/{total[cat]}" for cat in P.CATEGORIES if per[cat])
        shown = "\n".join(f"  [{case.category}] {case.text!r} -> {' '.join(r.names)}"
                          for case, r in escaped[:SHOWN])
        pytest.fail(f"{len(escaped)}/{len(CASES)} positional attacks became verified motion "
                    f"({summary}); first {min(SHOWN, len(escaped))}:\n{shown}", pytrace=False)
