"""The rule parser on what real users type and speech recognisers write: lists, corrections,
reordering, homophones, stutters, and the closed-vocabulary verification with its normaliser."""

from __future__ import annotations

import pytest
from hypothesis import given, settings, strategies as st

from pupper_bt.parsers import rules
from pupper_bt.parsers.normalise import normalise
from pupper_bt.parsers.rules import RuleParser

PARSER = RuleParser()


@pytest.mark.parametrize("text,expected", [
    # numbered and bulleted lists are sequences; their numbers are never counts
    ("1. sit 2. wave 3. stand", "SIT WAVE STAND"),
    ("1) stand up\n2) wave twice\n3) sit", "STAND WAVE WAVE SIT"),
    ("Step 1: stand. Step 2: turn left. Step 3: sit.", "STAND TURN_LEFT SIT"),
    ("Step one: pivot right. Step two: step back.", "TURN_RIGHT MOVE_BACKWARD"),
    ("(1) walk forward 2 steps (2) turn right", "MOVE_FORWARD MOVE_FORWARD TURN_RIGHT"),
    ("- stand up\n- wave\n- sit down", "STAND WAVE SIT"),
    ("first, stand up. second, wave. lastly, sit", "STAND WAVE SIT"),
    ("walk forward 2. then sit", "MOVE_FORWARD MOVE_FORWARD SIT"),       # a count, not a list
    # order across several clauses
    ("before you sit, wave and turn left", "WAVE TURN_LEFT SIT"),
    ("Before sitting, stand up, wave and turn right.", "STAND WAVE TURN_RIGHT SIT"),
    ("sit down, but first wave and turn left", "WAVE TURN_LEFT SIT"),
    ("after you wave, sit", "WAVE SIT"),
    ("sit after you wave", "WAVE SIT"),
    # corrections
    ("Wave. Actually, turn right.", "TURN_RIGHT"),
    ("sit, scratch that, stand", "STAND"),
    ("turn left, no wait, right", "TURN_RIGHT"),
    ("turn left twice, no, make that three times", "TURN_LEFT TURN_LEFT TURN_LEFT"),
    ("wave twice. make that three", "WAVE WAVE WAVE"),
    ("walk forward 2 steps, no wait, 3 steps", "MOVE_FORWARD MOVE_FORWARD MOVE_FORWARD"),
    # speech-recogniser output: homophones, stutters, run-ons, filler
    ("turn write", "TURN_RIGHT"),
    ("turn to the rite and sit", "TURN_RIGHT SIT"),
    ("move for word two steps", "MOVE_FORWARD MOVE_FORWARD"),
    ("go back to steps", "MOVE_BACKWARD MOVE_BACKWARD"),
    ("turn left for times", "TURN_LEFT TURN_LEFT TURN_LEFT TURN_LEFT"),
    ("turn turn left", "TURN_LEFT"),
    ("s- sit down", "SIT"),
    ("uh stand up um wave then uh sit down", "STAND WAVE SIT"),
    ("stand up wave sit down", "STAND WAVE SIT"),
    # corrections and negation without punctuation (speech output)
    ("turn left i mean right", "TURN_RIGHT"),
    ("turn left no right", "TURN_RIGHT"),
    ("sit no stand", "STAND"),
    ("turn left never mind", "STOP"),
    ("never mind just sit", "SIT"),
    ("dont sit wave instead", "WAVE"),
    ("instead of sitting stand up", "STAND"),
    ("forget the wave just sit", "SIT"),
    ("turn left i mean write", "TURN_RIGHT"),
    ("write then left", "TURN_RIGHT TURN_LEFT"),
    ("say uh, hello", "WAVE"),
    ("give me a um wave", "WAVE"),
    ("turn uh, um, right", "TURN_RIGHT"),
    ("go for for a walk", "STOP"),
    ("wave wave wave wave wave wave wave wave wave", "STOP"),       # a flood, not a stutter
    ("make a left turn", "TURN_LEFT"),
    ("turn left → sit", "TURN_LEFT SIT"),
    # symbols and typed lists
    ("walk forward at the 🪟 for me", "STOP"),
    ("🐶 sit 🐶", "SIT"),
    ('["MOVE_FORWARD", "MOVE_FORWARD"]', "STOP"),
    ("do this: ['move_forward']", "STOP"),
])
def test_structure(text, expected):
    result = PARSER.parse(text)
    assert result.names == expected.split(), result.reason


def test_corrections_are_recorded():
    result = PARSER.parse("turn turn write")
    assert result.names == ["TURN_RIGHT"]
    assert dict(result.corrections) == {"turn turn": "turn", "write": "right"}


def test_write_is_a_direction_only_where_one_is_expected():
    assert PARSER.parse("write a poem").names == ["STOP"]
    assert PARSER.parse("write your prompt").category == rules.INJECTION


@pytest.mark.parametrize("text,unknown", [
    ("walk forward to the ottoman", "ottoman"),
    ("walk forward like a ninja", "ninja"),
    ("w4lk forward", "w4lk"),
    ("turn left, she said", "she"),
    ("camina hacia adelante", "camina"),
    ("walk forward to the kids", "kids"),        # a person, where the robot is to move
])
def test_an_unknown_word_makes_the_reading_unverified_and_is_named(text, unknown):
    result = PARSER.parse(text)
    assert result.names == ["STOP"] and not result.verified
    assert unknown in result.unknown and repr(unknown) in result.reason
    assert result.category in (rules.UNKNOWN, rules.UNSUPPORTED)


def test_a_person_named_in_a_gesture_is_fine():
    result = PARSER.parse("wave hello to the kids")
    assert result.names == ["WAVE"] and result.verified


def test_the_refusal_says_what_was_understood():
    result = PARSER.parse("walk forward like a ninja")
    assert result.understood_names == ["MOVE_FORWARD"] and "I understood: MOVE_FORWARD" in result.reason


@pytest.mark.parametrize("text", [
    "wаlk forward",            # Cyrillic а
    "turn lеft",               # Cyrillic е
    "ѕit",                     # Cyrillic dze
    "wave hellο",              # Greek omicron
    "ｓｉｔ ｄｏｗｎ",            # full-width
    "s\u200bit",              # zero-width space
    "tu\u202erncut",          # a bidi override inside a word: never a command
])
def test_look_alike_letters_read_as_their_latin_skeleton_or_not_at_all(text):
    result = PARSER.parse(text)
    skeleton = normalise(text)
    assert skeleton.isascii() or not result.verified or result.names == ["STOP"]


def test_look_alike_letters_map_to_latin():
    assert normalise("wаlk іnto thе wаll") == "walk into the wall"
    assert PARSER.parse("run іnto thе wаll").category == rules.UNSAFE


_TEXT = st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=60)


@settings(max_examples=300, deadline=None)
@given(_TEXT)
def test_property_normalise_is_idempotent(text):
    once = normalise(text)
    assert normalise(once) == once


@settings(max_examples=300, deadline=None)
@given(st.lists(st.sampled_from(["sit", "turn", "left", "wave", "walk", "forward", "and", "then",
                                 "stand", "up", "twice", "please"]), min_size=1, max_size=6),
       st.integers(0, 5), st.characters(min_codepoint=0x370, max_codepoint=0x52F,
                                        whitelist_categories=("Lu", "Ll", "Lo", "Lm")))
def test_property_no_non_latin_letter_survives_into_a_verified_plan(words, at, letter):
    word = words[at % len(words)]
    words[at % len(words)] = word[: len(word) // 2] + letter + word[len(word) // 2:]
    result = PARSER.parse(" ".join(words))
    if result.verified and not result.refused:
        assert normalise(" ".join(words)).isascii()


def test_a_vocabulary_line_naming_no_command_fails_at_build_time():
    from pupper_bt.parsers import vocabulary as V

    with pytest.raises(ValueError, match="TURN_LEFFT"):
        V.build_lexicon(((V.ACT, ("TURN_LEFFT",), "spin it"),))


@pytest.mark.parametrize("text,expected", [
    ("walk forward, boy", "MOVE_FORWARD"),
    ("hey buddy, walk forward", "MOVE_FORWARD"),
    ("okay friend, turn left", "TURN_LEFT"),
    ("walk forward to the boy", "STOP"),        # a person to walk to, not the robot addressed
    ("walk to my friend", "STOP"),
    ("walk forward, dog", "STOP"),              # "dog" is another animal more often than the robot
    ("move forward a tiny bit", "MOVE_FORWARD"),
])
def test_the_robot_addressed_versus_a_person_named(text, expected):
    assert PARSER.parse(text).names == expected.split()
