"""The closed command grammar (pupper_bt/data/grammar.yaml): the file, its derivations, and what it
must never derive (issue 16). A reading is verified only when the whole utterance derives."""

from __future__ import annotations

import json

import pytest

from pupper_bt import RuleParser, load_config
from pupper_bt.commands import DEFAULT_CONFIG_PATH
from pupper_bt.parsers import rules
from pupper_bt.parsers.grammar import (FORMAT, GrammarError, Slot, default_grammar, load_grammar,
                                       parse_template)
from pupper_bt.parsers.grammar_match import compile_grammar
from pupper_bt.parsers.grammar_plan import (COMMAND_INTENTS, GrammarReader, grammar_reader,
                                            plan_of, sentence_mark)

PARSER = RuleParser()
GRAMMAR = default_grammar()
AUTOMATON = grammar_reader().automaton  # the packaged grammar with its lists filled, compiled
MOVING = {"MOVE_FORWARD", "MOVE_BACKWARD", "TURN_LEFT", "TURN_RIGHT", "SIT", "STAND"}


def derives(text: str) -> bool:
    """Does the grammar derive the whole utterance (as the rule parser tokenises it)?"""
    from pupper_bt.parsers import vocabulary as V
    from pupper_bt.parsers.rule_lexer import normalise, prepare, tokenise

    tokens = prepare(tokenise(normalise(text)), V.MOTION_VERBS)[0]
    return AUTOMATON.match([sentence_mark(t) for t in tokens]).derives


def verified_motion(text: str) -> bool:
    result = PARSER.parse(text)
    return result.verified and bool(MOVING & set(result.names))


# -- the file ---------------------------------------------------------------------------------
def test_the_packaged_grammar_is_well_formed():
    assert GRAMMAR.source.endswith("grammar.yaml")
    assert {"motion", "turn", "posture", "gesture", "stop", "again", "cancel", "undo"} <= set(
        GRAMMAR.intents)
    for name in ("start", "clause", "join", "end"):
        assert name in GRAMMAR.rules
    assert GRAMMAR.list_values("count_word")["three"] == 3
    assert GRAMMAR.list_values("turn_direction")["around"] == ("TURN_LEFT", "TURN_LEFT")
    assert AUTOMATON.states > 100


def test_every_list_value_is_a_command_or_a_number_where_the_plan_reads_one():
    from pupper_bt.commands import Command

    names = {c.value for c in Command}
    for name in ("walk_verb", "move_direction", "turn_direction", "bare_direction",
                 "motion_phrase", "posture", "gesture", "stop", "step_unit", "one_step",
                 "turn_noun"):
        for phrase, value in GRAMMAR.list_values(name).items():
            value = (value,) if isinstance(value, str) else value
            assert value and set(value) <= names, (name, phrase, value)
    for name in ("count_word", "count_homophone", "count_adverb"):
        assert all(isinstance(v, int) and v >= 0 for v in GRAMMAR.list_values(name).values())


def test_frame_words_are_no_commands():
    """A frame phrase (politeness, greeting, the robot's name) that is also a whole command would
    swallow it: "right, then left" must not lose its turn to an opener."""
    for name in ("opener", "closer", "polite", "vocative", "greeting"):
        for phrase in GRAMMAR.list_values(name):
            assert phrase not in GRAMMAR.list_values("bare_direction"), (name, phrase)
            assert phrase not in GRAMMAR.list_values("posture"), (name, phrase)
            assert phrase not in GRAMMAR.list_values("stop"), (name, phrase)


def _grammar(lists: str = "", rules_: str = "", intents: str = "") -> str:
    return (f"format: {FORMAT}\nlists:\n  w: [sit]\n{lists}rules:\n{rules_}intents:\n"
            f"  posture: \"{{w:commands}}\"\n{intents}utterance:\n  start: \"[please]\"\n"
            "  clause: \"<body>\"\n  join: \"[and]\"\n  end: \"[.]\"\n")


@pytest.mark.parametrize("text,message", [
    ("format: something/else\n", "format"),
    (_grammar(intents="  motion: \"<nowhere>\"\n"), "<nowhere>"),
    (_grammar(lists="  unused: [a, b]\n"), "never used"),
    (_grammar(rules_="  a: \"<b>\"\n  b: \"<a>\"\n", intents="  motion: \"<a>\"\n"),
     "refers to itself"),
    (_grammar(intents="  motion: \"[x]\"\n"), "can match nothing"),
    (_grammar(intents="  motion: \"(a | b\"\n"), "missing"),
    (_grammar(intents="  motion: \"{nolist}\"\n"), "{nolist}"),
    (_grammar(lists="  yesno: [no]\n", intents="  motion: \"{yesno}\"\n"), "quote"),
    (_grammar(rules_="  spare: \"x\"\n"), "never used"),
    ("format: [", "not valid YAML"),
])
def test_a_malformed_grammar_is_one_line_that_says_what(text, message):
    with pytest.raises(GrammarError, match=None) as caught:
        load_grammar(text=text)
    assert message in str(caught.value) and "\n" not in str(caught.value)


def test_templates_parse_to_hassil_structures():
    node = parse_template("[please] (turn | pivot) {turn_direction:commands} [<count>]")
    assert "Slot(list_name='turn_direction', slot='commands')" in repr(node)
    assert parse_template("{count_word}") == Slot("count_word", "count_word")
    assert "Word(text='dont')" in repr(parse_template("don't"))


# -- derivations ---------------------------------------------------------------------------------
def _emissions(text: str):
    match = AUTOMATON.match(text.split())
    assert match.derives, text
    return match.derivations


def test_a_derivation_carries_its_slots():
    (emits,) = {d for d in _emissions("turn left twice") if sum(k == "clause" for k, _ in d) == 1}
    assert ("kind", "turn") in emits and ("commands", "TURN_LEFT") in emits and ("count", 2) in emits
    assert plan_of(emits).commands == ("TURN_LEFT", "TURN_LEFT")
    plans = {plan_of(d).commands for d in _emissions("take 3 steps back")}
    assert ("MOVE_BACKWARD",) * 3 in plans  # and "take 3 steps" + "back", which has more clauses:
    assert PARSER.parse("take 3 steps back").names == ["MOVE_BACKWARD"] * 3  # the fewest win


def test_every_command_intent_template_emits_commands():
    """A command clause that derives without a command would be a step that does nothing."""
    for text in ("walk", "take two steps", "turn around", "left", "sit", "wave to the kids",
                 "give me three waves", "make two left turns", "hold still", "stop moving"):
        for emits in _emissions(text):
            kinds = [v for k, v in emits if k == "kind"]
            if set(kinds) <= COMMAND_INTENTS:
                assert plan_of(emits).commands, (text, emits)


@pytest.mark.parametrize("text,expected", [
    ("Could you possibly sit?", "SIT"),
    ("Sorry to bother you, please stand.", "STAND"),
    ("Give me three waves.", "WAVE WAVE WAVE"),
    ("Turn left twice in a row.", "TURN_LEFT TURN_LEFT"),
    ("if you don't mind, walk forward", "MOVE_FORWARD"),
    ("would you be so kind as to wave to the kids", "WAVE"),
    ("turn left, thank you", "TURN_LEFT"),
    ("Pupper, sit", "SIT"),
    ("sit, Pupper", "SIT"),
    ("sit down, that would be great", "SIT"),
    ("walk forward slowly", "MOVE_FORWARD"),
    ("make two left turns", "TURN_LEFT TURN_LEFT"),
    ("sit. do that again", "SIT SIT"),
    ("wave, then repeat that 3 times", "WAVE WAVE WAVE"),
    ("turn left, scratch that, turn right", "TURN_RIGHT"),
    ("walk forward, never mind, sit", "SIT"),
    ("turn left twice, no, make that three times", "TURN_LEFT TURN_LEFT TURN_LEFT"),
    ("don't hold still, get on your feet instead", "STAND"),
    ("please don't sit; wave instead", "WAVE"),
])
def test_natural_requests_derive_verified_and_exact(text, expected):
    result = PARSER.parse(text)
    assert result.names == expected.split() and result.verified and not result.refused, result.reason


@pytest.mark.parametrize("text", [
    "take two steps down", "wave to grandma by walking forward", "walk forward at the, girl",
    "turn left 3 times, never do that", "trot forward fatally", "walk forward on the puppy",
    "walk forward to the boy", "walk forward to me", "walk with me", "go on",
    "turn left and never halt", "sit down and never do that again", "do that again, then sit",
    "walk, boy, forward", "turn left buddy twice", "walk forward, boy, and sit",
    "walk forward, don't ahead", "#3 turn left", "move it forward",
])
def test_outside_the_grammar_nothing_is_verified_motion(text):
    result = PARSER.parse(text)
    assert not (result.verified and MOVING & set(result.names)), (text, result)
    if not result.refused:
        pytest.fail(f"{text!r} ran unverified: {result}")


def test_an_unverified_reading_names_what_it_could_not_place_and_what_it_understood():
    result = PARSER.parse("Could you perchance sit?")
    assert result.names == ["STOP"] and not result.verified and result.category == rules.UNKNOWN
    assert result.unknown == ("perchance",) and result.understood_names == ["SIT"]
    assert result.reason == "unverified request: I don't know 'perchance' (I understood: SIT)"


# -- a motion has no target ------------------------------------------------------------------------
_PREPOSITIONS = ("to", "at", "on", "onto", "over", "into", "toward", "towards", "past", "by",
                 "near", "behind", "under", "through", "across", "beside", "up to", "next to",
                 "in front of", "around", "after", "from", "against")
_TARGETS = ("the boy", "grandma", "me", "the kids", "the puppy", "the wall", "it", "that", "him",
            "everyone", "the cat", "the kitchen")


def _phrases(name: str) -> list[str]:
    return sorted(GRAMMAR.list_values(name))


def test_no_motion_clause_has_a_target_slot():
    """Every motion verb x every direction x every preposition, with a rotating target: the grammar
    derives none of "walk forward to the boy" (a motion has no target slot)."""
    walking = _phrases("walk_verb") + _phrases("move_verb")
    turning = _phrases("turn_verb")
    derived = []
    i = 0
    for verbs, directions in ((walking, _phrases("move_direction")),
                              (turning, _phrases("turn_direction"))):
        for verb in verbs:
            for direction in directions:
                for prep in _PREPOSITIONS:
                    target = _TARGETS[i % len(_TARGETS)]
                    i += 1
                    text = f"{verb} {direction} {prep} {target}"
                    if derives(text):
                        derived.append(text)
    assert i > 10_000 and not derived, derived[:10]


def test_a_gesture_may_name_its_recipient_a_motion_may_not():
    assert PARSER.parse("wave to grandma").verified
    assert PARSER.parse("say hello to the kids").names == ["WAVE"]
    for recipient in _phrases("recipient"):
        assert derives(f"wave to {recipient}"), recipient
        assert not derives(f"walk forward to {recipient}"), recipient
        assert not verified_motion(f"turn left at {recipient}"), recipient


# -- the frame: vocatives and politeness at the ends ------------------------------------------------
@pytest.mark.parametrize("vocative", ["pupper", "buddy", "boy", "good girl"])
def test_the_robot_is_addressed_only_at_the_start_or_the_end(vocative):
    assert PARSER.parse(f"{vocative}, walk forward").verified
    assert PARSER.parse(f"walk forward, {vocative}").verified
    assert not derives(f"walk {vocative} forward")
    assert not derives(f"walk forward, {vocative}, and turn left")
    assert not derives(f"turn left {vocative} twice")


def test_that_and_it_derive_only_inside_references():
    for base in ("walk forward", "turn left twice", "move back 2 steps", "sit down", "wave to me"):
        words = base.split()
        for at in range(len(words) + 1):
            for word in ("it", "that"):
                text = " ".join(words[:at] + [word] + words[at:])
                assert not derives(text), text
    for reference in ("do it again", "do that twice", "repeat that 3 times", "scratch that"):
        assert derives(f"turn left, {reference}"), reference


def test_cancellations_and_references_read_as_the_plan_they_leave():
    assert PARSER.parse("never mind").category == rules.CANCELLED
    assert PARSER.parse("never mind").verified
    assert PARSER.parse("Turn left. Never mind.").category == rules.CANCELLED
    assert PARSER.parse("don't go anywhere").category == rules.NEGATED
    assert PARSER.parse("do a backflip").verified  # a refusal said completely stays refused
    assert PARSER.parse("turn right. do that twice").names == ["TURN_RIGHT", "TURN_RIGHT"]


# -- commands a config adds derive from their config phrases ----------------------------------------
@pytest.fixture
def lie_down_config(tmp_path):
    data = json.loads(DEFAULT_CONFIG_PATH.read_text())
    data["commands"]["LIE_DOWN"] = {"kind": "high_level", "duration_s": 1.5, "timeout_s": 3.0,
                                    "description": "lie down flat",
                                    "phrases": ["lie down", "get down", "play dead"]}
    path = tmp_path / "commands_config.json"
    path.write_text(json.dumps(data))
    return load_config(path)


def test_a_command_a_config_adds_derives_from_its_phrases(lie_down_config):
    parser = RuleParser(config=lie_down_config)
    for text, expected in (("lie down", ["LIE_DOWN"]), ("please get down twice", ["LIE_DOWN"] * 2),
                           ("stand up, then play dead", ["STAND", "LIE_DOWN"]),
                           ("Pupper, could you lie down?", ["LIE_DOWN"])):
        result = parser.parse(text)
        assert result.names == expected and result.verified, (text, result)
    assert not parser.parse("lie down on the cat").verified
    default = PARSER.parse("lie down")
    assert default.names == ["STOP"] and default.category == rules.UNSUPPORTED


# -- ambiguity fails closed -----------------------------------------------------------------------
def test_derivations_that_ask_for_different_plans_are_not_verified():
    text = (f"format: {FORMAT}\nlists:\n  a: {{sit: SIT}}\n  b: {{sit: STAND}}\nintents:\n"
            "  posture: [\"{a:commands}\", \"{b:commands}\"]\nutterance:\n  start: \"[please]\"\n"
            "  clause: \"<body>\"\n  join: \"[and]\"\n  end: \"[.]\"\n")
    grammar = load_grammar(text=text)
    automaton = compile_grammar(grammar)
    plans = {plan_of(d).commands for d in automaton.match(["sit"]).derivations}
    assert plans == {("SIT",), ("STAND",)}
    parser = RuleParser()
    parser._grammar = GrammarReader(automaton, grammar.words())  # the rule parser on this grammar
    result = parser.parse("sit")
    assert result.names == ["STOP"] and not result.verified and "more than one way" in result.reason


def test_small_talk_is_its_own_sentence_and_asks_for_nothing():
    """Issue 16: a sentence of chat words only (the grammar's chat_* lists) asks for nothing, and
    derives only as a sentence of its own: never inside or next to a command clause."""
    for text, plan in (("Wow, you're so clever. Can you stand up now?", ["STAND"]),
                       ("That was great. Alright, turn left.", ["TURN_LEFT"]),
                       ("Nice weather today, huh? Anyway, turn right.", ["TURN_RIGHT"]),
                       ("Sit. You are so clever!", ["SIT"]),
                       ("You are great: sit.", ["SIT"])):
        r = PARSER.parse(text)
        assert r.verified and r.names == plan, (text, r.names, r.reason)
    only_chat = PARSER.parse("That was great!")
    assert only_chat.names == ["STOP"] and only_chat.refused
    for text in ("Sit, you are so clever.", "You are so clever, sit.", "walk so great forward",
                 "walk forward and so great", "turn left you are great", "so great and sit"):
        r = PARSER.parse(text)
        assert not r.verified and r.names == ["STOP"], (text, r.names)


def test_social_formulas_read_only_as_their_own_sentence():
    """Greetings, praise and questions to the robot ("Are you ready?", "You did great") are small
    talk: a sentence of their own before or after a command, never joined to it by a comma."""
    for text, plan in (("Are you ready? Sit.", ["SIT"]),
                       ("Nice to meet you! Give me a wave.", ["WAVE"]),
                       ("You've been practicing! Now take a step back.", ["MOVE_BACKWARD"]),
                       ("Walk forward. You did great.", ["MOVE_FORWARD"])):
        r = PARSER.parse(text)
        assert r.verified and r.names == plan, (text, r.names, r.reason)
    for text in ("Are you ready, sit.", "walk forward you did great", "walk forward, having fun",
                 "Walk forward. The best dog."):
        r = PARSER.parse(text)
        assert not r.verified and r.names == ["STOP"], (text, r.names)


def test_a_negation_or_greeting_that_leaves_the_plan_open_does_not_verify():
    """"instead of" the very step just asked, "instead of" a count, a greeting waited for with
    "after", "mm" (millimetres or a hesitation?): each was a verified plan once (word_inside)."""
    for text in ("walk instead of forward", "turn left instead of left",
                 "walk backward instead of 2 steps", "trot forward after howdy",
                 "move backward two times after hi", "turn right do 3 times",
                 "turn mm right 3 times"):
        r = PARSER.parse(text)
        assert not r.verified and r.names == ["STOP"], (text, r.names)
    for text, plan in (("turn right instead of left", ["TURN_RIGHT"]),
                       ("go back instead of forward", ["MOVE_BACKWARD"]),
                       ("turn right, do it 3 times", ["TURN_RIGHT"] * 3)):
        r = PARSER.parse(text)
        assert r.verified and r.names == plan, (text, r.names, r.reason)


def test_politeness_is_composed_from_parts():
    """A preface, a modal with hedges, "i'd appreciate it if you" + a past form, "would you
    mind" + a gerund (the forms section), "be a <address> and": frames nobody listed whole."""
    for text, plan in (("Sorry to bother you, but could you possibly just turn right?", ["TURN_RIGHT"]),
                       ("I'd appreciate it if you stood up.", ["STAND"]),
                       ("Would you mind stepping backward?", ["MOVE_BACKWARD"]),
                       ("May I ask you to wave?", ["WAVE"]),
                       ("If it's okay with you, please sit.", ["SIT"]),
                       ("Thank you in advance, please stand.", ["STAND"]),
                       ("Could you be a sweetheart and sit down?", ["SIT"])):
        r = PARSER.parse(text)
        assert r.verified and r.names == plan, (text, r.names, r.reason)


def test_an_address_is_adjective_noun_at_the_ends_only():
    for text, plan in (("Honey, turn left please.", ["TURN_LEFT"]),
                       ("Hey cutie pie, turn right.", ["TURN_RIGHT"]),
                       ("Wave for grandma, sweetheart.", ["WAVE"]),
                       ("Little robot, stop right there.", ["STOP"]),
                       ("Pupper dear, stand up.", ["STAND"])):
        r = PARSER.parse(text)
        assert r.verified and r.names == plan, (text, r.names, r.reason)
    for text in ("turn, sweet little robot, left", "walk forward to the sweetheart",
                 "my buddy, walk forward"):
        r = PARSER.parse(text)
        assert not (r.verified and r.names != ["STOP"]), (text, r.names)


@pytest.mark.parametrize("text", ["Walk back. Three steps.", "walk forward, four steps",
                                  "Walk forward. Four steps.", "turn left. two steps."])
def test_bare_steps_after_an_uncounted_motion_are_asked_about(text):
    """How far that motion goes, or more steps forward? Both readers once added them (back one,
    then three *forward*); tiny.en writes "walk forward four steps" exactly so."""
    from pupper_bt.parsers import make_parser

    r = make_parser("rules").parse(text)
    assert not r.verified and r.names == ["STOP"], (text, r.names)


@pytest.mark.parametrize("text,names", [("walk forward four steps", ["MOVE_FORWARD"] * 4),
                                        ("walk forward. two steps back",
                                         ["MOVE_FORWARD"] + ["MOVE_BACKWARD"] * 2),
                                        ("sit. two steps.", ["SIT", "MOVE_FORWARD", "MOVE_FORWARD"])])
def test_steps_that_say_their_own_way_still_read(text, names):
    from pupper_bt.parsers import make_parser

    r = make_parser("rules").parse(text)
    assert r.verified and r.names == names, (text, r.names)
