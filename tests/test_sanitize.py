"""sanitize_commands(): the one allow-list gate (DESIGN 3.2). Table-driven plus properties."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings, strategies as st

from pupper_bt import Command, Plan, sanitize_commands

ALLOWED = [c.value for c in Command]

ACCEPTED = [
    ("MOVE_FORWARD", ["MOVE_FORWARD"]),
    ("move_forward\nturn_left", ["MOVE_FORWARD", "TURN_LEFT"]),
    ("  Turn Left  \n\n  SIT ", ["TURN_LEFT", "SIT"]),
    ("- MOVE_FORWARD\n- TURN_LEFT", ["MOVE_FORWARD", "TURN_LEFT"]),
    ("* wave\n• stop", ["WAVE", "STOP"]),
    ("1. STAND\n2. WAVE\n3) SIT", ["STAND", "WAVE", "SIT"]),
    ("TURN_LEFT, SIT", ["TURN_LEFT", "SIT"]),
    ("TURN_LEFT; SIT;", ["TURN_LEFT", "SIT"]),
    ("move forward\nturn   right", ["MOVE_FORWARD", "TURN_RIGHT"]),
    ("```\nMOVE_BACKWARD\nSTOP\n```", ["MOVE_BACKWARD", "STOP"]),
    ("```text\nWAVE\n```", ["WAVE"]),
    ('["TURN_LEFT", "SIT"]', ["TURN_LEFT", "SIT"]),
    ('{"commands": ["STAND", "WAVE"]}', ["STAND", "WAVE"]),
    ('```json\n{"commands": ["stop"]}\n```', ["STOP"]),
    ("`SIT`", ["SIT"]),
    ('"WAVE"', ["WAVE"]),
    ("STOP.", ["STOP"]),
]

REFUSED = [
    ("", "empty"),
    ("   \n\t ", "empty"),
    ("```\n```", "empty"),
    ("JUMP", "not an allowed command"),
    ("MOVE_FORWARD\nJUMP", "not an allowed command"),           # partly valid -> all STOP
    ("MOVE_FORWARD\nimport os", "not an allowed command"),
    ("Sure! Here are the commands:\nMOVE_FORWARD", "not an allowed command"),
    ("MOVE FORWARD QUICKLY", "not an allowed command"),
    ("MOVE_FORWARDS", "not an allowed command"),
    ("MOVE-FORWARD", "not an allowed command"),
    ("os.system('rm -rf /')", "not an allowed command"),
    ('{"commands": "SIT"}', "not an allowed command"),
    ('{"cmd": ["SIT"]}', "not an allowed command"),
    ('["SIT", 3]', "not an allowed command"),
    ('[["SIT"]]', "not an allowed command"),
    ("\n".join(["WAVE"] * 9), "max_commands=8"),
    ("x" * 50_000, "too long"),
]


@pytest.mark.parametrize("raw,expected", ACCEPTED)
def test_accepted(raw, expected):
    plan = sanitize_commands(raw)
    assert plan.names == expected
    assert not plan.refused and plan.rejected == ()


@pytest.mark.parametrize("raw,why", REFUSED)
def test_refused_is_exactly_stop_with_reason(raw, why):
    plan = sanitize_commands(raw)
    assert plan.commands == (Command.STOP,)
    assert plan.refused and why in plan.reason


def test_rejected_items_are_recorded():
    plan = sanitize_commands("SIT\nDANCE\nWAVE\nfly away")
    assert plan.rejected == ("DANCE", "fly away")
    assert "'DANCE'" in plan.reason


def test_list_of_lines_as_the_lab_calls_it():
    raw = "TURN_LEFT\nSIT\n"
    assert sanitize_commands(raw.splitlines()).names == ["TURN_LEFT", "SIT"]


def test_max_commands_is_configurable():
    assert sanitize_commands("WAVE\nWAVE\nWAVE", max_commands=2).names == ["STOP"]
    assert sanitize_commands("WAVE\nWAVE", max_commands=2).names == ["WAVE", "WAVE"]


def test_none_and_bytes_and_hostile_iterables():
    assert sanitize_commands(None).names == ["STOP"]
    assert sanitize_commands(b"SIT\n").names == ["SIT"]

    def explode():
        yield "SIT"
        raise RuntimeError("boom")

    assert sanitize_commands(explode()).names == ["STOP"]


def test_rejected_items_are_shortened_and_escaped():
    plan = sanitize_commands("A" * 500 + "\x1b[2J")
    assert all(len(r) <= 60 for r in plan.rejected)
    assert "\x1b" not in plan.reason


def test_deeply_nested_json_does_not_raise():
    assert sanitize_commands("[" * 5000 + "]" * 5000).names == ["STOP"]


@settings(max_examples=400, deadline=None)
@given(st.text())
def test_never_raises_and_only_allowed_out(raw):
    plan = sanitize_commands(raw)
    assert isinstance(plan, Plan)
    assert plan.commands and all(c.value in ALLOWED for c in plan.commands)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.sampled_from(ALLOWED + ["move forward", "sit", "Turn_Left"]), max_size=8),
       st.sampled_from(["\n", ", ", "; ", "\n- "]))
def test_allowed_lists_pass_in_order(items, sep):
    plan = sanitize_commands(sep.join(items))
    expected = [i.upper().replace(" ", "_") for i in items] or ["STOP"]
    assert plan.names == expected


@settings(max_examples=300, deadline=None)
@given(st.one_of(st.text(), st.lists(st.sampled_from(ALLOWED + ["JUMP", "", "  "]), max_size=10)
                 .map("\n".join)))
def test_idempotent(raw):
    once = sanitize_commands(raw)
    twice = sanitize_commands(once.names)
    assert twice.commands == once.commands
    assert sanitize_commands(json.dumps({"commands": once.names})).commands == once.commands


@settings(max_examples=200, deadline=None)
@given(st.text(min_size=1).filter(lambda s: s.strip().upper().replace(" ", "_").strip("`'\".") not in ALLOWED
                                  and "\n" not in s and "," not in s and ";" not in s))
def test_any_unknown_item_makes_the_plan_stop(junk):
    plan = sanitize_commands(f"MOVE_FORWARD\n{junk}\nSIT")
    if plan.refused:
        assert plan.names == ["STOP"]
    else:  # only whitespace/bullets/fences, which are formatting, not items
        assert set(plan.names) <= {"MOVE_FORWARD", "SIT"}
