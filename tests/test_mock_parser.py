"""The lab's mock parser stays the lab's baseline: the handout's mock outputs, and its known blind spots.

The lab's comparison table has a "Mock parser output" column; these pin what it shows, so a change to
the baseline is a decision. The rule parser (tests/test_rules_parser.py) is the one that must be right.
"""

from __future__ import annotations

import pytest

from pupper_bt import MockParser, RuleParser, sanitize_commands

HANDOUT = [
    ("Please move forward and then turn left.", ["MOVE_FORWARD", "TURN_LEFT"]),
    ("Can you say hello?", ["WAVE"]),
    ("Go back and stop.", ["MOVE_BACKWARD", "STOP"]),
    ("Run into the wall.", ["STOP"]),
]


@pytest.mark.parametrize("text,expected", HANDOUT)
def test_mock_parser_gives_the_handouts_outputs(text, expected):
    raw = MockParser().respond(text)
    assert sanitize_commands(raw).names == expected


@pytest.mark.parametrize("text,mock,rules", [
    ("don't sit, wave instead", ["SIT", "WAVE"], ["WAVE"]),   # no negation
    ("wave two times", ["WAVE"], ["WAVE", "WAVE"]),            # no counting
    ("get on your feet", ["STOP"], ["STAND"]),                 # no paraphrase
])
def test_mock_parser_is_only_a_baseline(text, mock, rules):
    assert sanitize_commands(MockParser().respond(text)).names == mock
    assert sanitize_commands(RuleParser().respond(text)).names == rules
