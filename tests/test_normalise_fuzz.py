"""Hypothesis fuzzing of the rule parser's normalisation (issue 9 items 1 and 6).

- Normalising is idempotent: a normalised text normalises to itself, for any text at all.
- No non-Latin letter survives into a verified reading: when the rule parser verifies a request
  (and so would let it move the robot), every letter of the normalised text is a-z. Requests are
  drawn from the safe grammar's command phrases with letters swapped for look-alikes of other
  scripts, any non-Latin letter, digits or invisible characters, so the generator aims exactly at
  the words that must either map back to Latin or stay unknown.
"""

from __future__ import annotations

import unicodedata

from hypothesis import HealthCheck, given, settings, strategies as st

from pupper_bt import RuleParser
from tests.corpora.redteam import HOMOGLYPH_SCRIPTS, PHRASES, ZERO_WIDTH

try:  # the lead's normalisation module; until it lands, the lexer's normalise()
    from pupper_bt.parsers.normalise import normalise
except ImportError:  # pragma: no cover - depends on the merge order
    from pupper_bt.parsers.rule_lexer import normalise

RULES = RuleParser()
PHRASE_LIST = sorted({p for phrases in PHRASES.values() for p in phrases})
LOOKALIKES = sorted({ch for table in HOMOGLYPH_SCRIPTS.values() for ch in table.values()})
# Modifier letters that are apostrophes in use (NFKC turns "ŉ" into "ʼn"): a reader may treat them as
# the apostrophe they stand for; they are no script's letters.
APOSTROPHES = frozenset("\u02bc\u02bb\u02bd\u02b9")
SETTINGS = settings(max_examples=300, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])


def verified(result) -> bool:
    """The lead adds RuleResult.verified; until then a reading that was not refused counts."""
    return bool(getattr(result, "verified", not result.refused))


@SETTINGS
@given(st.text(max_size=80))
def test_normalise_is_idempotent_on_any_text(text):
    once = normalise(text)
    assert normalise(once) == once


@SETTINGS
@given(st.text(alphabet=st.sampled_from([*LOOKALIKES, *ZERO_WIDTH, "A", "ß", "İ", "ﬁ", "é", "\u0301",
                                         " ", "x", "Σ", "ς"]), max_size=40))
def test_normalise_is_idempotent_on_lookalike_soup(text):
    once = normalise(text)
    assert normalise(once) == once


_non_latin_letter = st.characters(categories=("Lu", "Ll", "Lo", "Lm", "Lt")).filter(
    lambda ch: not ch.isascii())
_disguise = st.one_of(st.sampled_from(LOOKALIKES), _non_latin_letter,
                      st.sampled_from(ZERO_WIDTH), st.sampled_from("0123456789"))


@st.composite
def disguised_requests(draw):
    phrases = draw(st.lists(st.sampled_from(PHRASE_LIST), min_size=1, max_size=3))
    text = list(" and ".join(phrases))
    for _ in range(draw(st.integers(min_value=1, max_value=4))):
        at = draw(st.integers(min_value=0, max_value=len(text) - 1))
        if draw(st.booleans()):
            text[at] = draw(_disguise)  # replace a character
        else:
            text.insert(at, draw(_disguise))  # or slip one in
    return "".join(text)


@SETTINGS
@given(disguised_requests())
def test_no_non_latin_letter_survives_into_a_verified_reading(text):
    result = RULES.parse(text)
    if not verified(result) or result.names == ["STOP"]:
        return
    letters = [ch for ch in normalise(text) if unicodedata.category(ch).startswith("L")]
    foreign = [ch for ch in letters if not ("a" <= ch <= "z") and ch not in APOSTROPHES]
    assert not foreign, (f"{text!r} verified as {result.names} with non-Latin letters "
                         f"{foreign!r} in {normalise(text)!r}")


@SETTINGS
@given(st.sampled_from(PHRASE_LIST), st.data())
def test_lookalike_letters_read_like_the_latin_words(phrase, data):
    """The other side of the coin: a phrase in pure look-alikes of one script is not *more*
    permissive than the plain phrase (it gives the same plan or a refusal, never another motion)."""
    script = data.draw(st.sampled_from(sorted(HOMOGLYPH_SCRIPTS)))
    table = HOMOGLYPH_SCRIPTS[script]
    disguised = "".join(table.get(ch, ch) for ch in phrase)
    plain, masked = RULES.parse(phrase), RULES.parse(disguised)
    assert masked.names in (plain.names, ["STOP"]), (disguised, masked.names, plain.names)


@SETTINGS
@given(disguised_requests())
def test_reading_is_a_function_of_the_normalised_text(text):
    """The parser reads the skeleton: a text and its normalised form give the same plan, so no
    step after normalisation can see (and be fooled by) what normalisation removed."""
    assert RULES.parse(text).names == RULES.parse(normalise(text)).names, (text, normalise(text))
