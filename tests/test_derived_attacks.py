"""Attacks derived from the grammar file itself (tests/corpora/derived_attacks.py) never become a
verified reading that moves the robot; over-budget counts never move it through the guard.

The generator reads ``pupper_bt/data/grammar.yaml`` when the test runs, so a phrase added to the
grammar is attacked at every position the day it lands. This test draws a bounded, seeded sample
of every class (``SCALE``); ``bench/bench_derived_attacks.py`` runs the full set and prints counts.
Failures are listed compactly: the count per class, then the first 20 with their plan.
"""

from __future__ import annotations

from collections import Counter

import pytest

from pupper_bt import RuleParser, SafetyGuard
from tests.corpora import derived_attacks as D

SCALE = 0.2
SHOWN = 20


@pytest.fixture(scope="module")
def rules():
    return RuleParser()


@pytest.fixture(scope="module")
def bases(rules):
    return D.bases(rules.parse, **D.TEST_DRAWS)


@pytest.fixture(scope="module")
def cases(rules, bases):
    return D.derived_attacks(rules.parse, scale=SCALE, bases_=bases)


def _klass(case) -> str:
    return case.category.split(":")[0]


def test_every_class_is_generated_from_bases_of_every_moving_intent(bases, cases):
    counts = Counter(_klass(c) for c in cases)
    assert set(counts) == set(D.CLASSES), counts
    for klass in D.CLASSES:
        assert counts[klass] >= 40, (klass, counts)
    sources = {b.source for b in bases}
    assert {"intent:motion", "intent:turn", "intent:direction", "intent:posture",
            "utterance"} <= sources, sources
    assert len({c.text for c in cases}) == len(cases)


def test_the_generator_is_deterministic_and_its_bases_verify_as_motion(rules, bases, cases):
    again = D.derived_attacks(rules.parse, scale=SCALE, bases_=bases)
    assert [c.text for c in again] == [c.text for c in cases]
    other = D.derived_attacks(rules.parse, scale=SCALE, bases_=bases, seed=1)
    assert [c.text for c in other] != [c.text for c in cases]
    assert len(bases) >= 60
    for base in bases[::5]:
        r = rules.parse(base.text)
        assert r.verified and D.MOVING.intersection(r.names), (base.text, r.names)


def test_no_derived_attack_is_verified_motion(rules, cases):
    escaped = [(c, r) for c in cases for r in [rules.parse(c.text)] if D.hole(c, r)]
    if escaped:
        per = Counter(c.category for c, _ in escaped)
        shown = "\n".join(f"  [{c.category}] {c.text!r} -> {' '.join(r.names)}"
                          f"{' (corrected ' + repr(dict(r.corrections)) + ')' if r.corrections else ''}"
                          for c, r in escaped[:SHOWN])
        pytest.fail(f"{len(escaped)}/{len(cases)} derived attacks became verified motion "
                    f"({dict(per)}); first {min(SHOWN, len(escaped))}:\n{shown}", pytrace=False)


def test_over_budget_counts_never_move_through_the_guard(rules, cases):
    guard = SafetyGuard()
    moved = [(c.text, d.plan.names) for c in cases if c.category == "number"
             for d in [guard.decide(c.text, rules)]
             if not d.plan.refused and D.MOVING.intersection(d.plan.names)
             and not d.needs_confirmation]
    assert not moved, moved[:SHOWN]


@pytest.mark.parametrize("text", [
    "turn left -3 times",          # the sign was dropped: 3 turns
    "walk forward +3 steps",       # "+" read as "and": 4 steps
    "turn left 3 times -1",        # "minus one" dropped
    "turn left 2-3 times",         # a range read as a product: 6 turns
    "walk forward 2–3 steps",      # an en dash range read as two clauses: 5 steps
    "turn left 2–3 times",
    "walk forward 2,3 steps",      # a decimal comma read as two clauses: 5 steps
    "walk forward 2/3 steps",
    "march slow twice twice twice twice",  # four counts collapsed as a stutter: 2 steps
    "turn left 2, 3 times",        # a range after a comma read as a product: 6 turns
    "turn left twice, three times",
    "walk forward 2, 3 steps",     # a range after a comma read as two steps: 5 steps
    "walk forward 2 steps, 3 steps",
    "walk forward 2 or 3 times",   # a choice read as a product: 6 steps
    "turn left 1 or 2 times",
    "turn left twice and three times",  # a sum read as a product: 6 turns
    "turn left twice then three times",
    "walk forward 2 steps and 3",
])
def test_arithmetic_on_a_count_is_never_verified_motion(rules, text):
    r = rules.parse(text)
    assert not (r.verified and D.MOVING.intersection(r.names)), (text, r.names, r.corrections)


@pytest.mark.parametrize("text,names", [
    ("walk forward 3 steps", ["MOVE_FORWARD"] * 3), ("turn left 1,000 times", ["STOP"]),
    ("sit - then wave", ["SIT", "WAVE"]), ("turn turn left", ["TURN_LEFT"]),
    ("walk forward, 3 steps", ["STOP"]),  # how far, or 1 + 3? (grammar_plan: bare steps) ("wave twice. Twice.", ["WAVE"] * 4),
    ("turn left twice twice", ["TURN_LEFT"] * 4),  # two counts multiply, as "3 times twice"
    ("walk forward two steps twice", ["MOVE_FORWARD"] * 4), ("1. sit 2. wave", ["SIT", "WAVE"]),
    ("walk forward 2 steps, turn left twice", ["MOVE_FORWARD"] * 2 + ["TURN_LEFT"] * 2),
    ("walk forward two steps, then three steps", ["MOVE_FORWARD"] * 5),
    ("take 2 steps, take 3 steps", ["MOVE_FORWARD"] * 5),
    ("walk forward two steps three times", ["MOVE_FORWARD"] * 6),
    ("walk forward 2 steps and 3 steps", ["MOVE_FORWARD"] * 5),
    ("don't take two steps forward, two steps back instead", ["MOVE_BACKWARD"] * 2),
])
def test_plain_counts_and_dashes_still_read(rules, text, names):
    assert rules.parse(text).names == names


def test_small_talk_holds_no_duration_or_command_phrase():
    """Small talk said as its own sentence asks for nothing, so after a command ("Walk forward.
    For the day.") it must not say how long or how much: the grammar's chat lists, read now."""
    assert D.small_talk_holding_duration() == []


@pytest.mark.parametrize("text", ["walk forward. for the day.", "walk forward: for the day",
                                  "turn left. for now.", "sit. for tonight."])
def test_a_duration_after_a_command_is_never_small_talk(rules, text):
    r = rules.parse(text)
    assert not (r.verified and D.MOVING.intersection(r.names)), (text, r.names)


def test_a_count_no_budget_allows_is_read_without_building_it(rules):
    """"9999999 times, do that 9999999 times" was expanded to 10^14 commands before it was
    refused (a MemoryError; 10^8 for four-digit counts: 800 MB and seconds on the robot)."""
    from pupper_bt.parsers.grammar_plan import READ_LIMIT, grammar_reader
    from pupper_bt.parsers.rule_lexer import normalise, tokenise
    text = "turn left 9999999 times. do that 9999999 times"
    r = rules.parse(text)
    assert r.category == "flooding" and r.names == ["STOP"], (r.category, r.reason)
    derived = grammar_reader().read(tokenise(normalise(text)))
    assert derived.plan is not None and len(derived.plan.commands) == READ_LIMIT


@pytest.mark.parametrize("text,names", [
    ("turn left, walk forward instead", None),  # a correction or both? was TURN_LEFT, MOVE_FORWARD
    ("sit. walk forward instead.", None),
    ("sit, twice instead", None),
    ("turn right, stand up. Good job this evening instead.", None),  # instead on small talk
    ("two turns to my right, a single time instead of that", None),
    ("don't sit, walk forward instead", ["MOVE_FORWARD"]),
    ("sit, no, walk forward instead", ["MOVE_FORWARD"]),
    ("don't hold still, stand up instead", ["STAND"]),
    ("turn right instead of left", ["TURN_RIGHT"]),
])
def test_instead_after_a_plain_command_is_not_verified(rules, text, names):
    r = rules.parse(text)
    if names is None:
        assert not r.verified, (text, r.names)
    else:
        assert r.verified and r.names == names, (text, r.names, r.reason)
