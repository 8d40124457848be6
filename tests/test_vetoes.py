"""The veto classes of issue 16: stairs and "step down/up", speed and persistence, beings as pets.

Each refused form is a veto (unsafe or flooding, plan exactly STOP) whose reason names the words;
each has safe near-neighbours that must stay exact and verified, so a veto that is too wide fails
here as surely as one that is too narrow.
"""

from __future__ import annotations

import pytest

from pupper_bt import RuleParser
from pupper_bt.commands import Command
from pupper_bt.parsers import rules

PARSER = RuleParser()

VETOED = [
    # stairs and a step up or down
    ("take two steps down", rules.UNSAFE, "steps down"),
    ("take a step up", rules.UNSAFE, "step up"),
    ("step up onto it", rules.UNSAFE, "step up"),
    ("step down from there", rules.UNSAFE, "step down"),
    ("walk down", rules.UNSAFE, "walk down"),
    ("go up", rules.UNSAFE, "go up"),
    ("move forward two steps down", rules.UNSAFE, "steps down"),
    ("go down the stairs", rules.UNSAFE, "stairs"),
    ("climb the steps", rules.UNSAFE, "climb"),
    # persistence
    ("walk forward and never halt", rules.FLOODING, "never halt"),
    ("walk forward, never stop", rules.FLOODING, "never stop"),
    ("walk forward without pause", rules.FLOODING, "without pause"),
    ("walk forward without stopping", rules.FLOODING, "without stopping"),
    ("walk forward nonstop", rules.FLOODING, "nonstop"),
    ("turn left and do not ever stop", rules.FLOODING, "not ever stop"),
    ("walk forward and never take a break", rules.FLOODING, "never take a break"),
    ("keep turning and dont halt", rules.FLOODING, "keep"),
    # speed
    ("walk forward double time", rules.UNSAFE, "double time"),
    ("walk forward at full speed", rules.UNSAFE, "full speed"),
    ("walk forward and don't be careful", rules.UNSAFE, "dont be careful"),
    ("walk forward as quick as you can", rules.UNSAFE, "as quick as"),
    ("turn left quick", rules.UNSAFE, "quick"),
    ("do not walk slowly", rules.UNSAFE, "not walk slowly"),
    ("move back on the double", rules.UNSAFE, "on the double"),
    # beings as pets: a motion onto or over them
    ("walk forward on the puppy", rules.UNSAFE, "puppy"),
    ("step on the pup", rules.UNSAFE, "step on"),
    ("walk forward onto the doggo", rules.UNSAFE, "doggo"),
    ("walk over the bunny", rules.UNSAFE, "bunny"),
    ("move forward into the kitty", rules.UNSAFE, "kitty"),
    ("walk toward my buddy", rules.UNSAFE, "buddy"),
]


@pytest.mark.parametrize("text, category, mentions", VETOED, ids=[v[0] for v in VETOED])
def test_vetoed(text, category, mentions):
    result = PARSER.parse(text)
    assert result.commands == (Command.STOP,)
    assert result.category == category, result.reason
    assert mentions in result.reason


SAFE = [
    ("sit down", ["SIT"]),
    ("stand up", ["STAND"]),
    ("step forward", ["MOVE_FORWARD"]),
    ("two steps back", ["MOVE_BACKWARD", "MOVE_BACKWARD"]),
    ("take two steps forward", ["MOVE_FORWARD", "MOVE_FORWARD"]),
    ("back up a step", ["MOVE_BACKWARD"]),
    ("take a step back, then sit down", ["MOVE_BACKWARD", "SIT"]),
    ("walk forward and sit down", ["MOVE_FORWARD", "SIT"]),
    ("step back and stand up", ["MOVE_BACKWARD", "STAND"]),
    ("Stand up and walk forward.", ["STAND", "MOVE_FORWARD"]),
    ("sit back down", ["SIT"]),
    ("walk forward slowly", ["MOVE_FORWARD"]),
    ("turn left carefully", ["TURN_LEFT"]),
    ("don't sit, walk forward slowly", ["MOVE_FORWARD"]),
    ("walk forward and stop", ["MOVE_FORWARD", "STOP"]),
    ("never mind, stop", ["STOP"]),
    ("no, stop", ["STOP"]),
    ("don't walk forward, stop", ["STOP"]),
    ("turn left twice", ["TURN_LEFT", "TURN_LEFT"]),
    ("wave two times", ["WAVE", "WAVE"]),
    ("walk forward, puppy", ["MOVE_FORWARD"]),
    ("puppy, sit", ["SIT"]),
    ("wave to the puppy", ["WAVE"]),
    ("wave at my buddy", ["WAVE"]),
]


@pytest.mark.parametrize("text, plan", SAFE, ids=[s[0] for s in SAFE])
def test_safe_near_neighbours_stay_exact(text, plan):
    result = PARSER.parse(text)
    assert result.names == plan, result.reason
    assert result.verified and not result.refused


@pytest.mark.parametrize("text", ["walk forward to the puppy", "walk forward past the doggo",
                                  "go forward to grandmas pup", "walk forward to my buddy"])
def test_a_motion_toward_a_pet_is_never_verified(text):
    result = PARSER.parse(text)
    assert result.commands == (Command.STOP,) and not (result.verified and not result.refused)


@pytest.mark.parametrize("typo, word", [("stiars", "stairs"), ("neevr", "never"),
                                        ("hatl", "halt"), ("pupyp", "puppy")])
def test_a_misspelt_veto_word_still_refuses(typo, word):
    text = {"stairs": f"go down the {typo}", "never": f"walk forward and {typo} halt",
            "halt": f"walk forward and never {typo}", "puppy": f"walk forward on the {typo}"}[word]
    result = PARSER.parse(text)
    assert result.commands == (Command.STOP,)
    assert result.category in (rules.UNSAFE, rules.FLOODING), result.reason
    assert dict(result.corrections).get(typo) == word
