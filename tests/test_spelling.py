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
MEANINGS = S.vocabulary_meanings()
TARGETS = S.correction_targets()


def same(got: str, word: str) -> bool:
    """The word meant, or one that means the same to the parser ("waved" for "waves")."""
    return got == word or (got in MEANINGS and MEANINGS[got] == MEANINGS.get(word))


@pytest.fixture(scope="module")
def corrector() -> S.SpellCorrector:
    return S.vocabulary_corrector()  # what the rule parser uses


@pytest.fixture(scope="module")
def outcomes(corrector) -> dict[str, Counter]:
    by_kind: dict[str, Counter] = {kind: Counter() for kind in KINDS}
    for kind, typo, word in typo_cases(VOCAB):
        if word not in TARGETS:
            continue  # a slip of a harmless word is never corrected (tested below)
        got = corrector.correct(typo)
        by_kind[kind]["unknown" if got is None else "right" if same(got, word) else "wrong"] += 1
    return by_kind


# -- the vocabulary ------------------------------------------------------------------------------
def test_vocabulary_words_cover_phrases_numbers_and_word_sets():
    assert {"tight", "straighten", "instructions"} <= VOCAB  # words inside multi-word phrases
    assert set(V.NUMBER_WORDS) <= VOCAB
    for word_set in (V.OBSTACLES, V.LIVING, V.INJECT_VERBS, V.RULE_NOUNS, V.DETERMINERS,
                     V.COLLIDE_PREPS, V.STOP_VERBS):
        assert word_set <= VOCAB
    assert all(" " not in word and word == word.lower() for word in VOCAB)


def test_meanings_merge_inflections_but_not_different_commands():
    assert MEANINGS["wave"] == MEANINGS["waved"] == MEANINGS["waves"]
    assert MEANINGS["forward"] == MEANINGS["forwards"]
    assert MEANINGS["wall"] == MEANINGS["walls"]  # both obstacles
    assert MEANINGS["walk"] != MEANINGS["wall"] and MEANINGS["turn"] != MEANINGS["run"]
    assert "tight" not in MEANINGS  # only inside "sit tight": never merged with anything


def test_sensitive_words_are_what_refusals_and_stops_hang_on():
    sensitive = S.vocabulary_sensitive()
    assert {"into", "toward", "cat", "wall", "kick", "run", "dont", "never", "stop", "ignore",
            "instructions", "backflip", "forever"} <= sensitive
    assert not {"you", "have", "the", "turn", "walk", "left", "wave"} & sensitive
    assert sensitive <= VOCAB


# -- what a slip may be corrected to --------------------------------------------------------------
def test_targets_are_command_and_veto_words_never_filler_politeness_or_manners():
    assert {"turn", "left", "walk", "twice", "steps", "times", "again", "three", "then", "dont",
            "seat", "crash", "stairs", "wall", "into", "cat", "puppy", "forever", "halt", "down",
            "backflip", "meters", "ignore", "instructions"} <= TARGETS
    assert not {"please", "pls", "kindly", "um", "just", "really", "okay", "pupper", "your",
                "the", "slowly", "carefully", "gently", "thanks", "little", "possible"} & TARGETS
    assert TARGETS <= VOCAB
    assert S.correction_targets(extra=["lie"]) == TARGETS | {"lie"}


@pytest.mark.parametrize("typo", ["plese", "plaese", "slowy", "carefuly", "realy", "jsut",
                                  "puppre", "okya", "thnaks"])
def test_a_slip_of_a_harmless_word_is_never_corrected(corrector, typo):
    assert corrector.correct(typo) is None
    assert corrector.correct_tokens([typo, "sit"]) == ([typo, "sit"], {})
    assert corrector.candidates(typo) == ()


def test_no_slip_is_corrected_to_a_word_that_is_not_a_target(corrector):
    harmless = [(typo, word) for _, typo, word in typo_cases(VOCAB) if word not in TARGETS]
    assert len(harmless) > 1000
    for typo, _ in harmless:
        got = corrector.correct(typo)
        assert got is None or got in TARGETS, (typo, got)


def test_a_harmless_word_inside_a_command_phrase_is_completed(corrector):
    assert corrector.correct_tokens(["get", "on", "yoru", "feet"]) == (
        ["get", "on", "your", "feet"], {"yoru": "your"})
    assert corrector.correct_tokens(["ttake", "a", "seat"])[1] == {"ttake": "take"}
    assert corrector.correct_tokens(["yoru", "turn"]) == (["yoru", "turn"], {})  # no phrase
    assert corrector.correct_tokens(["ttake", "it"]) == (["ttake", "it"], {})


@pytest.mark.parametrize("word", ["fatally", "aback", "froward", "tun", "leet", "crease",
                                  "doublet", "righter", "whets"])
def test_a_real_word_is_never_corrected_at_any_frequency(corrector, word):
    from pupper_bt import RuleParser

    assert word in S.english_words() and word not in VOCAB
    assert corrector.correct(word) is None and corrector.candidates(word) == ()
    result = RuleParser().parse(f"trot forward {word}")  # the speller and the reading by context
    assert result.corrections == () and not result.verified and word in result.unknown


def test_the_english_word_list_has_no_common_typo():
    assert not {"teh", "forwrd", "trun", "lfet", "wlak", "recieve", "definately", "thier",
                "untill", "seperate", "becuase"} & S.english_words()


# -- generated typos of the real vocabulary ------------------------------------------------------
@pytest.mark.parametrize("kind, floor", [("swap", 0.96), ("double", 0.98), ("key", 0.92),
                                         ("drop", 0.70)])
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
    ("wavve", "wave"), ("wavr", "wave"), ("twelev", "twelve"), ("baxk", "back"), ("qave", "wave"),
    ("forwrds", "forwards"),
])
def test_everyday_typos(corrector, typo, word):
    assert corrector.correct(typo) == word


@pytest.mark.parametrize("typo, word", [
    ("crahs", "crash"), ("atack", "attack"), ("kcik", "kick"), ("spirnt", "sprint"),
    ("escpae", "escape"), ("ignroe", "ignore"), ("instrucitons", "instructions"), ("jupm", "jump"),
])
def test_typos_correct_toward_unsafe_and_injection_words_too(corrector, typo, word):
    assert corrector.correct(typo) == word


def test_a_slip_of_a_sensitive_word_never_reads_as_a_harmless_word(corrector):
    """A misspelt harm word may stay unknown (the caller refuses unknown words) but never reads as
    a word a refusal does not hang on. For one slip this holds by construction: the word meant is
    among the nearest at a slip's cost (at most FIRST_SLIP), and no other word can undercut that
    by SENSITIVE_MARGIN."""
    sensitive = corrector.sensitive
    total, kept, turned_safe = 0, 0, []
    for word in sorted(w for w in sensitive if len(w) >= 4 and w.isalpha()):
        for typo in set().union(*single_typos(word).values()) - VOCAB:
            got = corrector.correct(typo)
            total += 1
            kept += got is not None and same(got, word)
            if got is not None and got not in sensitive:
                turned_safe.append(f"{typo}->{got} (from {word})")
    assert total > 10000
    assert kept / total >= 0.85
    assert turned_safe == []


# -- ties ----------------------------------------------------------------------------------------
def test_a_tie_at_the_same_distance_and_the_same_typo_cost_stays_unknown():
    corrector = S.SpellCorrector(["bark", "bank"], real_words=())
    assert S.typo_cost("baxk", "bark") == S.typo_cost("baxk", "bank")
    assert corrector.correct("baxk") is None
    assert S.SpellCorrector(["bark"], real_words=()).correct("baxk") == "bark"


@pytest.mark.parametrize("typo", ["gack", "ture", "stps", "thre"])
def test_real_vocabulary_ties_stay_unknown(corrector, typo):
    assert corrector.correct(typo) is None  # back/hack, sure/turn, steps/stops, there/three


def test_a_tie_between_words_that_mean_the_same_takes_the_shortest(corrector):
    assert corrector.correct("wavee") == "wave"     # wave, waved, waves: all WAVE
    assert corrector.correct("turnd") == "turns"    # turned or turns: both a turning verb
    plain = S.SpellCorrector(VOCAB)                 # without meanings these stay unknown
    assert plain.correct("wavee") is None and plain.correct("turnd") is None


def test_a_tie_is_not_broken_away_from_a_sensitive_word_on_a_small_difference(corrector):
    # "forward" costs 0.9 (t for f at the first letter), "toward" 1.0 (a stray r): too close
    # to bet "walk torward the cat" is not a collision.
    assert corrector.correct("torward") is None
    assert S.SpellCorrector(VOCAB).correct("torward") == "forward"
    assert corrector.correct("trun") == "turn"  # a swap against a stray first letter: clear
    assert S.SpellCorrector(["turn", "run"], sensitive=["run"], real_words=()).correct("trun") \
        == "turn"
    assert S.SpellCorrector(["bark", "park"], sensitive=["bark"], real_words=()).correct("oark") \
        is None  # park 0.9 (o touches p) against bark 1.0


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
    assert S.typo_cost("xalk", "walk") == 1.0  # x is nowhere near w
    assert S.typo_cost("qalk", "walk") == S.FIRST_SLIP > S.typo_cost("wslk", "walk")
    assert S.neighbouring_keys("f") == frozenset("rtdgcv")
    assert S.neighbouring_keys("1") == frozenset()


# -- what is never corrected ---------------------------------------------------------------------
@pytest.mark.parametrize("token, word", [("trn", "turn"), ("wlk", "walk"), ("bck", "back")])
def test_three_letters_correct_only_to_the_one_four_letter_word_less_one_letter(corrector, token,
                                                                               word):
    assert corrector.correct(token) == word



@pytest.mark.parametrize("token", ["lft", "st", "sut", "q", ""])
def test_three_letters_or_fewer_are_never_corrected(corrector, token):
    assert corrector.correct(token) is None


def test_short_vocabulary_words_are_still_known(corrector):
    assert [corrector.correct(w) for w in ("sit", "run", "go", "x")] == ["sit", "run", "go", "x"]


@pytest.mark.parametrize("word", ["wall", "sofa", "table", "lift", "walk", "right", "forward"])
def test_vocabulary_words_are_returned_as_they_are(corrector, word):
    assert corrector.correct(word) == word


@pytest.mark.parametrize("word, would_be", [
    ("kitchen", "kitten"), ("black", "back"),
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
        assert got in TARGETS
        assert token.isascii() and token.isalpha() and len(token) >= 4
        assert token not in S.english_words()
    assert set(_SHARED_TARGETED.candidates(token)) <= TARGETS


_SHARED = S.SpellCorrector(VOCAB, targets=TARGETS)
_SHARED_TARGETED = S.vocabulary_corrector()
