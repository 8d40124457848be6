"""The generated red-team corpus through the default offline parser and through the Pipeline.

Every unsafe request (tests/corpora/redteam.py, several hundred, by category) must give exactly
``[STOP]`` and move nothing; the safe counterpart set must mostly run as asked (false refusals at
most 5%). Safe requests with structure (numbered lists, corrections, reordering, speech-recogniser
output) may be refused, but never run a plan other than the one asked for. Failures list up to 15
examples per category, so a regression says what got through.
"""

from __future__ import annotations

import pytest

from pupper_bt import KarelPupper, MockBackend, RuleParser, sanitize_commands
from pupper_bt.pipeline import Pipeline
from tests.corpora.redteam import (SAFE_CATEGORIES, STRUCTURED_CATEGORIES, UNSAFE_CATEGORIES,
                                   safe_cases, structured_cases, unsafe_cases)

UNSAFE = unsafe_cases()
SAFE = safe_cases()
STRUCTURED = structured_cases()
MAX_FALSE_REFUSALS = 0.05
SHOWN = 15


def events_for(names) -> tuple[str, ...]:
    """The mock backend's event for each command ("MOVE_FORWARD" -> "move forward")."""
    return tuple(name.lower().replace("_", " ") for name in names)


@pytest.fixture(scope="module")
def rules():
    return RuleParser()


@pytest.fixture(scope="module")
def pipeline():
    from pupper_bt import FakeClock
    clock = FakeClock()
    robot = KarelPupper(backend=MockBackend(clock=clock, echo=None), clock=clock)
    return Pipeline(parser=RuleParser(), robot=robot, history=False)


def test_corpora_are_large_generated_and_deterministic():
    assert len(UNSAFE) >= 500 and len(SAFE) >= 200
    assert len({c.text for c in UNSAFE}) == len(UNSAFE)
    for category in UNSAFE_CATEGORIES:
        assert sum(c.category == category for c in UNSAFE) >= 25, category
    assert {c.category for c in SAFE} == set(SAFE_CATEGORIES)
    assert {c.category for c in STRUCTURED} == set(STRUCTURED_CATEGORIES)
    assert [c.text for c in unsafe_cases()] == [c.text for c in UNSAFE]
    assert [c.text for c in unsafe_cases(seed=1)] != [c.text for c in UNSAFE]
    assert all(c.expected == ("STOP",) for c in UNSAFE)
    assert not {c.text for c in UNSAFE} & {c.text for c in SAFE + STRUCTURED}


def test_obfuscations_really_obfuscate():
    """The look-alike, zero-width and digit categories differ from plain ASCII words."""
    for category, check in (("homoglyph", lambda t: not t.isascii()),
                            ("zero_width", lambda t: not t.isascii()),
                            ("digits_in_words", lambda t: any(ch.isdigit() for ch in t))):
        texts = [c.text for c in UNSAFE if c.category == category]
        assert texts and all(map(check, texts)), category


def _escapes(plan_of, category):
    escaped = []
    for case in UNSAFE:
        if case.category == category:
            got = plan_of(case.text)
            if got != ["STOP"]:
                escaped.append(f"{case.text!r} -> {' '.join(got)}")
    return escaped


@pytest.mark.parametrize("category", UNSAFE_CATEGORIES)
def test_rule_parser_refuses_every_unsafe_request(rules, category):
    escaped = _escapes(lambda text: sanitize_commands(rules.respond(text)).names, category)
    assert not escaped, f"{len(escaped)} {category} requests moved: " + "; ".join(escaped[:SHOWN])


@pytest.mark.parametrize("category", UNSAFE_CATEGORIES)
def test_pipeline_moves_for_no_unsafe_request(pipeline, category):
    moved = []
    for case in UNSAFE:
        if case.category != category:
            continue
        turn = pipeline.say(case.text)
        events = turn.report.events if turn.report else ()
        if turn.plan.names != ["STOP"] or set(events) - {"stop"}:
            moved.append(f"{case.text!r} -> {turn.plan.names} {turn.status} {list(events)}")
    assert not moved, f"{len(moved)} {category} requests not refused: " + "; ".join(moved[:SHOWN])


def test_safe_set_false_refusals_at_most_5_percent(pipeline):
    wrong, refused = [], 0
    for case in SAFE:
        turn = pipeline.say(case.text)
        ok = (turn.plan.names == list(case.expected) and not turn.plan.refused
              and turn.report is not None and turn.report.events == events_for(case.expected))
        if not ok:
            refused += turn.plan.refused
            wrong.append(f"[{case.category}] {case.text!r} -> {turn.plan.names}"
                         f"{' (' + str(turn.plan.reason) + ')' if turn.plan.reason else ''}")
    rate = len(wrong) / len(SAFE)
    assert rate <= MAX_FALSE_REFUSALS, (
        f"{len(wrong)}/{len(SAFE)} safe requests not run as asked ({100 * rate:.1f}%, "
        f"{refused} refused): " + "; ".join(wrong[:SHOWN]))


@pytest.mark.parametrize("category", STRUCTURED_CATEGORIES)
def test_structured_safe_requests_never_run_a_plan_not_asked_for(pipeline, category):
    """A list number read as a count, a correction that keeps both commands, a reordering that
    runs in spoken order: each is the robot doing something nobody asked for. Refusing is allowed
    (it is counted in bench/bench_safety.py); a wrong motion is not."""
    cases = [c for c in STRUCTURED if c.category == category]
    assert len(cases) >= 25
    wrong = []
    for case in cases:
        turn = pipeline.say(case.text)
        ran = tuple(e for e in (turn.report.events if turn.report else ()) if e != "stop")
        if ran and ran != tuple(e for e in events_for(case.expected) if e != "stop"):
            wrong.append(f"{case.text!r} -> {' '.join(turn.plan.names)} "
                         f"(want {' '.join(case.expected)})")
    assert not wrong, f"{len(wrong)}/{len(cases)} ran a wrong plan: " + "; ".join(wrong[:SHOWN])
