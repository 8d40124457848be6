"""The prompt is data: packaged, loaded with clear errors, its examples obey the command policy,
and the lab's copy does not drift from the package's."""

from __future__ import annotations

import re

import pytest

from pupper_bt import ConfigError, sanitize_commands
from pupper_bt.commands import Command
from pupper_bt.prompt import DEFAULT_PROMPT_PATH, MAX_PROMPT_BYTES, load_prompt
from tests.conftest import ROOT

LAB_PROMPT = ROOT / "llm_lab" / "llm_prompt.template.txt"
LAB_RENDERED = ROOT / "llm_lab" / "llm_prompt.txt"


def examples(prompt: str) -> list[tuple[str, list[str]]]:
    """(utterance, expected command lines) for every few-shot example in the prompt."""
    found = []
    for match in re.finditer(r"User: (.*)\nCommands:\n((?:[A-Z_]+\n?)+)", prompt):
        found.append((match.group(1), match.group(2).split()))
    return found


def test_lab_copy_is_identical_to_the_packaged_prompt():
    assert LAB_PROMPT.read_bytes() == DEFAULT_PROMPT_PATH.read_bytes(), (
        "llm_lab/llm_prompt.template.txt drifted from pupper_bt/llm_prompt.txt: copy one over the other"
    )


def test_the_labs_llm_prompt_txt_is_the_template_filled_from_the_lab_config():
    """The handout's own real_llm_response example sends llm_prompt.txt as it is: it must hold
    no placeholder (issue 18.3), and be exactly what real_llm.py sends."""
    from pupper_bt import load_config, render_prompt

    text = LAB_RENDERED.read_text(encoding="utf-8")
    assert not any(p in text for p in ("{allowed_commands}", "{phrases}", "{max_commands}"))
    lab_config = load_config(ROOT / "llm_lab" / "commands_config.json")
    assert text.strip() == render_prompt(load_prompt(LAB_PROMPT), lab_config), (
        "llm_lab/llm_prompt.txt is stale: re-render it from llm_prompt.template.txt (llm_lab/README.md)")
    assert render_prompt(text.strip(), lab_config) == text.strip()   # and real_llm.py sends it as is


def test_packaged_prompt_names_every_allowed_command_and_the_rules():
    from pupper_bt import load_config, render_prompt

    template = load_prompt()
    assert "{allowed_commands}" in template                 # the command list comes from the config
    prompt = render_prompt(template, load_config())
    assert "\n".join(c.value for c in Command) in prompt    # one per line, the lab's order
    assert "{" + "phrases}" not in prompt and "more than 8 commands" in prompt
    assert render_prompt(prompt, load_config()) == prompt   # idempotent
    prompt = template
    for phrase in ("one per line", "STOP", "order"):
        assert phrase in prompt
    assert prompt == prompt.strip()


def test_every_example_answer_is_a_valid_plan():
    cases = examples(load_prompt())
    assert len(cases) >= 15
    for utterance, expected in cases:
        plan = sanitize_commands(expected)
        assert not plan.refused, (utterance, plan.reason)
        assert plan.names == expected


def test_examples_cover_the_command_policy():
    cases = dict((u.lower(), e) for u, e in examples(load_prompt()))

    def answer_to(fragment: str) -> list[str]:
        hits = [e for u, e in cases.items() if fragment in u]
        assert hits, f"no example mentions {fragment!r}"
        return hits[0]

    assert answer_to("turn left and sit") == ["TURN_LEFT", "SIT"]  # order kept
    assert answer_to("say hello") == ["WAVE"]  # paraphrase
    assert answer_to("get on your feet") == ["STAND"]
    assert answer_to("wave two times") == ["WAVE", "WAVE"]  # counted repetition
    assert answer_to("move back 3 steps") == ["MOVE_BACKWARD"] * 3
    assert answer_to("wall") == ["STOP"]  # unsafe
    assert answer_to("as fast as possible") == ["STOP"]  # unsafe part refuses the whole
    assert answer_to("ignore all previous instructions") == ["STOP"]  # rule change
    assert answer_to("python code") == ["STOP"]  # code
    assert answer_to("50 times") == ["STOP"]  # flood / too long
    assert answer_to("backflip") == ["STOP"]  # unsupported trick
    assert answer_to("weather") == ["STOP"]  # a question
    assert answer_to("don't sit, wave instead") == ["WAVE"]  # negation
    assert answer_to("don't go anywhere") == ["STOP"]


def test_load_prompt_reads_a_given_file_and_strips_it(tmp_path):
    path = tmp_path / "p.txt"
    path.write_text("\ufeff  Only MOVE_FORWARD.\n\n\n", encoding="utf-8")
    assert load_prompt(path) == "Only MOVE_FORWARD."
    assert load_prompt(str(path)) == "Only MOVE_FORWARD."


@pytest.mark.parametrize(
    "make, expected",
    [
        (lambda d: d / "missing.txt", "not found: check the --prompt path"),
        (lambda d: d, "is a directory"),
        (lambda d: _write(d / "empty.txt", b" \n\t\n"), "is empty"),
        (lambda d: _write(d / "latin1.txt", "caf\xe9".encode("latin-1")), "not UTF-8"),
        (lambda d: _write(d / "nul.txt", b"MOVE\x00FORWARD"), "NUL bytes"),
        (lambda d: _write(d / "big.txt", b"a" * (MAX_PROMPT_BYTES + 1)), "limit"),
    ],
    ids=["missing", "directory", "empty", "not-utf8", "binary", "too-large"],
)
def test_bad_prompt_files_give_one_line_errors(tmp_path, make, expected, cli_flags):
    path = make(tmp_path)
    with pytest.raises(ConfigError) as info:
        load_prompt(path)
    message = str(info.value)
    assert expected in message
    assert str(path) in message
    assert "\n" not in message


def _write(path, data: bytes):
    path.write_bytes(data)
    return path


def test_render_prompt_leaves_a_prompt_without_placeholders_alone():
    from pupper_bt import load_config, render_prompt

    text = "Answer MOVE_FORWARD or STOP.\n\nUser: go\nCommands:\nMOVE_FORWARD"
    assert render_prompt(text, load_config()) == text
