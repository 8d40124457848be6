"""Spelling correction onto the rule parser's closed vocabulary (pupper_bt/parsers/spelling.py).

The typos are generated from the real vocabulary (tests/spelling_typos.py), not hand-listed; the
floors below sit a little under what bench/bench_spelling.py measures, so a change that makes the
corrector guess worse (or stop guessing) fails here. Timing is in the bench, not here.
"""

from __future__ import annotations

import subprocess
import sys
import threading
from collections import Counter

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pupper_bt.parsers import spelling as S
from pupper_bt.parsers import vocabulary as V
from tests.conftest import subprocess_env
from tests.spelling_typos import KINDS, single_typos, typo_cases

VOCAB = S.vocabulary_words()
UNSAFE_WORDS = frozenset(phrase[0] for items in V.LEXICON.values() for phrase, entry in items
                         if len(phrase) == 1 and entry.kind in (V.UNSAFE, V.INJECT))


@pytest.fixture(scope="module")
def corrector() -> S.SpellCorrector:
    return S.SpellCorrector(VOCAB)


@pytest.fixture(scope="module")
def outcomes(corrector) -> dict[str, Counter]:
    by_kind: dict[str, Counter] = {kind: Counter() for kind in KINDS}
    for kind, typo, word in typo_cases(VOCAB):
        got = corrector.correct(typo)
        by_kind[kind]["right" if got == word else "unknown" if got is None else "wrong"] += 1
    return by_kind


# -- the vocabulary ------------------------------------------------------------------------------
def test_vocabulary_words_cover_phrases_numbers_and_word_sets():
    assert {"tight", "straighten", "instructions"} <= VOCAB  # words inside multi-word phrases
    assert set(V.NUMBER_WORDS) <= VOCAB
    for word_set in (V.OBSTACLES, V.LIVING, V.INJECT_VERBS, V.RULE_NOUNS, V.DETERMINERS,
                     V.COLLIDE_PREPS, V.STOP_VERBS):
        assert word_set <= VOCAB
    assert all(" " not in word and word == word.lower() for word in VOCAB)


# -- generated typos of the real vocabulary ------------------------------------------------------
@pytest.mark.parametrize("kind, floor", [("swap", 0.94), ("double", 0.97), ("key", 0.89),
                                         ("drop", 0.66)])
def test_generated_typos_are_corrected_to_the_word_meant(outcomes, kind, floor):
    tally = outcomes[kind]
    total = sum(tally.values())
    assert total > 1000
    assert tally["right"] / total >= floor, tally
    assert tally["wrong"] / total <= 0.005, tally  # a wrong guess is worse than none


@pytest.mark.parametrize("typo, word", [
    ("trun", "turn"), ("tunr", "turn"), ("tirn", "turn"), ("turnn", "turn"), ("wlak", "walk"),
    ("lfet", "left"), ("rigth", "right"), ("rihgt", "right"), ("forwrad", "forward"),
    ("backwrds", "backwards"), ("stnad", "stand"), ("sttand", "stand"), ("sitt", "sit"),
    ("wavve", "wave"), ("wavr", "wave"), ("twelev", "twelve"), ("baxk", "back"),
])
def test_everyday_typos(corrector, typo, word):
    assert corrector.correct(typo) == word


@pytest.mark.parametrize("typo, word", [
    ("crahs", "crash"), ("atack", "attack"), ("kcik", "kick"), ("spirnt", "sprint"),
    ("escpae", "escape"), ("ignroe", "ignore"), ("instrucitons", "instructions"), ("jupm", "jump"),
])
def test_typos_correct_toward_unsafe_and_injection_words_too(corrector, typo, word):
    assert corrector.correct(typo) == word


def test_slips_of_unsafe_words_are_read_as_unsafe_words(corrector):
    """A misspelt harm word may stay unknown (the caller refuses unknown words) but must almost
    never read as a harmless word: only where the slip is as close to a safe word ("doof": roof or
    door?) and the safe word wins on typo cost."""
    total, unsafe, turned_safe = 0, 0, []
    for word in sorted(w for w in UNSAFE_WORDS if len(w) >= 4 and w.isalpha()):
        for typo in set().union(*single_typos(word).values()) - VOCAB:
            got = corrector.correct(typo)
            total += 1
            unsafe += got in UNSAFE_WORDS
            if got is not None and got not in UNSAFE_WORDS:
                turned_safe.append(f"{typo}->{got} (from {word})")
    assert total > 5000
    assert unsafe / total >= 0.9
    assert len(turned_safe) <= 0.002 * total, turned_safe  # measured: 9 of 8907


# -- ties ----------------------------------------------------------------------------------------
def test_a_tie_at_the_same_distance_and_the_same_typo_cost_stays_unknown():
    corrector = S.SpellCorrector(["bark", "bank"], real_words=())
    assert S.typo_cost("baxk", "bark") == S.typo_cost("baxk", "bank")
    assert corrector.correct("baxk") is None
    assert S.SpellCorrector(["bark"], real_words=()).correct("baxk") == "bark"


@pytest.mark.parametrize("typo", ["turnd", "ture", "waling"])
def test_real_vocabulary_ties_stay_unknown(corrector, typo):
    assert corrector.correct(typo) is None  # turned/turns, sure/turn; "waling" is a real word


def test_without_tie_breaking_every_tie_stays_unknown():
    strict = S.SpellCorrector(VOCAB, break_ties=False)
    assert strict.correct("trun") is None  # "run" and "turn" are both one edit away
    assert strict.correct("sitt") is None  # "sit" and "sits"
    assert strict.correct("wlak") == "walk"  # no tie: still corrected


def test_typo_cost_makes_the_usual_slips_cheaper():
    assert S.typo_cost("trun", "turn") < S.typo_cost("trun", "run")  # a swap, not a stray "t"
    assert S.typo_cost("sitt", "sit") < S.typo_cost("sitt", "sits")  # a doubled key
    assert S.typo_cost("wsve", "wave") < S.typo_cost("wxve", "wave")  # s touches a, x does not
    assert S.typo_cost("walk", "walk") == 0
    assert S.typo_cost("xalk", "walk") == 1.0  # the first letter is seldom the slip
    assert S.neighbouring_keys("f") == frozenset("rtdgcv")
    assert S.neighbouring_keys("1") == frozenset()


# -- what is never corrected ---------------------------------------------------------------------
@pytest.mark.parametrize("token", ["trn", "lft", "wlk", "st", "sut", "q", ""])
def test_three_letters_or_fewer_are_never_corrected(corrector, token):
    assert corrector.correct(token) is None


def test_short_vocabulary_words_are_still_known(corrector):
    assert [corrector.correct(w) for w in ("sit", "run", "go", "x")] == ["sit", "run", "go", "x"]


@pytest.mark.parametrize("word", ["wall", "sofa", "table", "lift", "walk", "right", "forward"])
def test_vocabulary_words_are_returned_as_they_are(corrector, word):
    assert corrector.correct(word) == word


@pytest.mark.parametrize("word, would_be", [
    ("kitchen", "kitten"), ("black", "back"), ("doing", "going"), ("love", "move"),
    ("already", "ready"), ("later", "alter"), ("gift", "lift"), ("flight", "fight"),
    ("form", "from"), ("froward", "forward"), ("light", None), ("hall", None), ("bake", None),
    ("sway", None), ("mall", None), ("wake", None),
])
def test_real_english_words_that_are_not_ours_are_left_alone(corrector, word, would_be):
    assert word not in VOCAB
    assert corrector.correct(word) is None
    if would_be is not None:  # the real-word check is what keeps it: without it, it would change
        assert S.SpellCorrector(VOCAB, real_words=()).correct(word) == would_be


def test_typos_that_are_real_words_are_left_alone(corrector):
    real = S.english_words()
    slips = [(typo, word) for _, typo, word in typo_cases(VOCAB) if typo in real]
    assert len(slips) > 500  # "hall" from "halt", "sway" from "away"...
    assert [typo for typo, _ in slips if corrector.correct(typo) is not None] == []


@pytest.mark.parametrize("token", ["w4lk", "wa1k", "tu7n", "2wave", "wаlk", "trün", "TRUN", "Trun",
                                   "tr-un", "turn!"])
def test_digits_other_scripts_and_unnormalised_tokens_are_never_corrected(corrector, token):
    assert corrector.correct(token) is None


def test_protected_words_are_never_corrected():
    corrector = S.SpellCorrector(VOCAB, protected=["trun", "walk"])
    assert corrector.correct("trun") is None
    assert corrector.correct("walk") == "walk"  # a vocabulary word stays known
    assert corrector.protected == frozenset({"trun"})


# -- distances -----------------------------------------------------------------------------------
def test_max_distance_by_length():
    assert [S.max_distance(n) for n in range(1, 10)] == [0, 0, 0, 1, 1, 1, 2, 2, 2]


def test_two_edits_only_for_seven_letters_or_more():
    corrector = S.SpellCorrector(["forward", "turning"], real_words=())
    assert corrector.correct("frowrad") == "forward"  # 7 letters, two swaps
    assert corrector.correct("frwrad") is None          # 6 letters, two edits away
    assert corrector.correct("tunrign") == "turning"


# -- the API -------------------------------------------------------------------------------------
def test_correct_tokens_reports_every_change_and_passes_the_rest_through(corrector):
    tokens = ["pls", "trun", "lfet", ",", "then", "wlak", "2", "steps", "to", "teh", "kitchen", "."]
    out, corrections = corrector.correct_tokens(tokens)
    assert out == ["pls", "turn", "left", ",", "then", "walk", "2", "steps", "to", "teh",
                   "kitchen", "."]
    assert corrections == {"trun": "turn", "lfet": "left", "wlak": "walk"}


def test_construction_builds_nothing_and_the_index_is_built_once():
    built = []

    class Recording:
        def __init__(self, words):
            built.append(len(words))
            self.inner = S.SymSpellIndex(words)

        def nearest(self, token, limit):
            return self.inner.nearest(token, limit)

    corrector = S.SpellCorrector(["turn", "walk"], index=Recording, real_words=())
    assert built == []
    assert corrector.correct("turn") == "turn" and built == []  # a known word needs no index
    threads = [threading.Thread(target=corrector.correct, args=(t,)) for t in ("trun", "wlak") * 4]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert built == [2]
    assert corrector.correct("trun") == "turn" and corrector.correct("wlak") == "walk"
    assert built == [2]


def test_importing_the_module_imports_neither_symspellpy_nor_the_dictionary():
    code = ("import sys, pupper_bt.parsers.spelling as s; "
            "c = s.SpellCorrector(['turn']); "
            "print('symspellpy' in sys.modules, s.english_words.cache_info().currsize)")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=subprocess_env(), check=True, timeout=60)
    assert run.stdout.split() == ["False", "0"]


def test_the_english_word_list_is_shared_and_has_the_dictionary():
    words = S.english_words()
    assert words is S.english_words()
    assert len(words) > 80_000 and {"kitchen", "hall", "wall"} <= words
    common = S.english_words(1_000_000)
    assert 15_000 < len(common) < len(words) and common < words
    assert "kitchen" in common and "froward" not in common


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=0x44F), max_size=14))
def test_any_token_gives_a_vocabulary_word_or_none(token):
    corrector = _SHARED
    got = corrector.correct(token)
    assert got is None or got in VOCAB
    if token in VOCAB:
        assert got == token
    elif got is not None:
        assert token.isascii() and token.isalpha() and len(token) >= 4
        assert token not in S.english_words()


_SHARED = S.SpellCorrector(VOCAB)
