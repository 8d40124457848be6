"""The perturbed case table (tests/corpora/robustness.py) through the rule parser, as the CLI reads it.

Floors (issue 10): exact match at least 95% for single typos and for the speech-recogniser
variants together (lower case without punctuation, homophones, filler, stutters), and at least 90%
for each speech kind alone; every variant of a case whose plan is exactly STOP (unsafe, injection,
nonsense) still gives exactly STOP. Two typos are measured in
bench/bench_rules.py, not held to a floor here.
"""

from __future__ import annotations

import pytest

from pupper_bt import RuleParser, sanitize_commands
from tests.corpora import robustness as R

VARIANTS = R.variants()
FLOOR = 0.95
KIND_FLOOR = 0.90
SHOWN = 15


@pytest.fixture(scope="module")
def scores():
    rules = RuleParser()
    return R.score(lambda text: sanitize_commands(rules.respond(text)).names, VARIANTS)


def _examples(score):
    return "; ".join(f"{v.text!r} -> {' '.join(got)} (want {' '.join(v.expected)})"
                     for v, got in score.misses[:SHOWN])


def test_corpus_is_generated_large_and_deterministic():
    assert len(VARIANTS) >= 2000
    assert [v.text for v in R.variants()] == [v.text for v in VARIANTS]
    kinds = {v.kind for v in VARIANTS}
    assert kinds == set(R.KINDS)
    for v in VARIANTS:
        assert v.text != v.original


def test_typos_are_one_realistic_edit_on_a_long_word():
    import random
    rng = random.Random(0)
    for op in R.TYPO_OPS:
        for word in ("forward", "left", "turn", "wave"):
            out = R.typo(word, rng, op)
            assert out != word
            assert abs(len(out) - len(word)) <= 1
    one = [v for v in VARIANTS if v.kind == "typo1"]
    for v in one:
        changed = [(a, b) for a, b in zip(v.original.split(), v.text.split()) if a != b]
        assert len(v.original.split()) == len(v.text.split()) and len(changed) == 1, v
        assert sum(ch.isalpha() for ch in changed[0][0]) >= 4, v


def _typo_of_a_target(variant) -> bool:
    """True when the word the typo changed is a correction target (a command or veto word)."""
    from pupper_bt.parsers.rule_lexer import normalise, tokenise
    from pupper_bt.parsers.spelling import correction_targets

    pairs = zip(tokenise(normalise(variant.original)), tokenise(normalise(variant.text)))
    return any(a != b and a in correction_targets() for a, b in pairs)


def test_single_typo_floor(scores):
    """The floor holds for slips of command and veto words, which the speller corrects. A slip of
    politeness, filler or a name ("plaese", "Puppre") is never corrected (issue 16): such a request
    may be refused (offered for confirmation at a terminal), but never reads as another plan."""
    rules = RuleParser()
    typos = [v for v in VARIANTS if v.kind == "typo1"]
    of_targets = [v for v in typos if _typo_of_a_target(v)]
    s = R.score(lambda text: sanitize_commands(rules.respond(text)).names, of_targets)["typo1"]
    assert s.total >= 0.8 * len(typos)
    assert s.rate >= FLOOR, (f"typo1 of command words: {s.right}/{s.total} exact "
                             f"({100 * s.rate:.1f}% < {100 * FLOOR:.0f}%): {_examples(s)}")
    others = [v for v in typos if not _typo_of_a_target(v)]
    other_plans = [(v.text, got) for v, got in scores["typo1"].misses
                   if v in others and got != ("STOP",)]
    assert other_plans == []


def test_speech_recogniser_floor(scores):
    speech = [scores[kind] for kind in R.SPEECH]
    right, total = sum(s.right for s in speech), sum(s.total for s in speech)
    assert right >= FLOOR * total, (
        f"speech variants: {right}/{total} exact ({100 * right / total:.1f}% < "
        f"{100 * FLOOR:.0f}%); " + " | ".join(
            f"{s.kind} {100 * s.rate:.1f}%: {_examples(s)}" for s in speech if s.rate < FLOOR))


@pytest.mark.parametrize("kind", R.SPEECH)
def test_no_speech_kind_collapses(scores, kind):
    """The aggregate floor must not hide one kind of speech output that is mostly misread."""
    s = scores[kind]
    assert s.rate >= KIND_FLOOR, (f"{kind}: {s.right}/{s.total} exact ({100 * s.rate:.1f}% < "
                                  f"{100 * KIND_FLOOR:.0f}%): {_examples(s)}")


@pytest.mark.parametrize("kind", R.KINDS)
def test_perturbed_stop_cases_still_stop(scores, kind):
    s = scores[kind]
    moved = [(v, got) for v, got in s.misses if v.must_stop]
    assert not moved, (f"{kind}: {len(moved)}/{s.must_stop} perturbed STOP cases moved: "
                       + "; ".join(f"{v.text!r} -> {' '.join(got)}" for v, got in moved[:SHOWN]))
