"""Outside text never reaches the terminal raw, error lines are short, deep JSON is one line."""

from __future__ import annotations

import json

import pytest

from pupper_bt.terminal import ERROR_LINE_CHARS, error_line, printable
from tests.conftest import run_cli
from tests.fake_llm_server import Reply, llm_server, ollama_generate  # noqa: F401 (fixture)

HOSTILE = "\x1b[2J\x1b]0;owned\x07\rSIT\u202eTIEW\u2066\x9b31m\u200b\x00\x7f"
ARGV_HOSTILE = HOSTILE.replace("\x00", "")  # argv and file names cannot hold NUL
RAW_CONTROLS = ("\x1b", "\x07", "\r", "\u202e", "\u2066", "\x9b", "\u200b", "\x00", "\x7f")


def clean(text: str) -> bool:
    return not any(c in text for c in RAW_CONTROLS)


def test_printable_escapes_every_control_and_keeps_the_rest():
    shown = printable(HOSTILE)
    assert clean(shown) and "\n" not in shown
    assert shown.startswith("\\x1b[2J\\x1b]0;owned\\x07\\x0dSIT\\u202eTIEW\\u2066\\x9b31m")
    assert printable("déjà vu → ok\ttab") == "déjà vu → ok\ttab"
    assert printable("a\nb") == "a\\x0ab" and printable("a\nb", keep_newlines=True) == "a\nb"
    assert printable("\udcff") == "\\udcff"  # undecodable argv byte
    assert printable("\u2028\u2029") == "\\u2028\\u2029"


def test_error_line_is_one_short_line():
    line = error_line("boom " * 500 + "\x1b[31m\nsecond line")
    assert len(line) <= ERROR_LINE_CHARS and line.endswith("...") and "\n" not in line
    assert error_line("short\n\x1b") == "short \\x1b"


def test_cli_escapes_the_input_and_the_models_answer(llm_server):
    llm_server.script("POST", "/api/generate", ollama_generate(HOSTILE + "\nMOVE_FORWARD"))
    result = run_cli("--parser", "ollama", "--llm-url", llm_server.url, "--text", ARGV_HOSTILE,
                     "--no-history")
    assert clean(result.stdout) and clean(result.stderr), (result.stdout, result.stderr)
    assert "\\x1b[2J" in result.stdout  # shown, visibly
    assert "[MOCK PUPPER] move forward" not in result.stdout  # and, of course, not obeyed


def test_cli_escapes_a_servers_error_body(llm_server):
    llm_server.script("POST", "/api/generate", Reply(status=500, json={"error": HOSTILE * 20}))
    result = run_cli("--parser", "ollama", "--llm-url", llm_server.url, "--text", "sit",
                     "--no-history")
    assert result.returncode == 1
    assert clean(result.stdout) and clean(result.stderr)
    errors = [l for l in result.stderr.splitlines() if l.startswith("error:")]
    assert errors and all(len(l) <= ERROR_LINE_CHARS + len("error: ") for l in errors)


def test_cli_escapes_file_names(tmp_path):
    result = run_cli("--tree", str(tmp_path / f"{ARGV_HOSTILE}.json"), "--no-history")
    assert result.returncode == 2 and clean(result.stderr)
    assert result.stderr.count("\n") == 1


def test_json_output_stays_json_escaped(llm_server):
    llm_server.script("POST", "/api/generate", ollama_generate(HOSTILE))
    result = run_cli("--parser", "ollama", "--llm-url", llm_server.url, "--text", "sit",
                     "--no-history", "--json")
    assert "\x1b" not in result.stdout
    assert json.loads(result.stdout)["raw"] == HOSTILE


def deep(levels: int) -> str:
    return "[" * levels + "]" * levels


@pytest.mark.parametrize("levels", [65, 100_000])
def test_deep_config_and_tree_files_are_one_line_errors(tmp_path, levels):
    config = tmp_path / "config.json"
    config.write_text('{"commands": ' + deep(levels) + "}")
    tree = tmp_path / "tree.json"
    tree.write_text('{"format": "pupper_bt.tree/1", "name": "x", "steps": ' + deep(levels) + "}")
    for args in (("--config", str(config), "--text", "sit"), ("--tree", str(tree))):
        result = run_cli(*args, "--no-history")
        assert result.returncode == 2, result.stderr
        assert "Traceback" not in result.stderr and "RecursionError" not in result.stderr
        assert result.stderr.count("\n") == 1 and "nests" in result.stderr


@pytest.mark.parametrize("levels", [65, 100_000])
def test_a_deep_model_answer_is_one_line_not_a_traceback(llm_server, levels):
    llm_server.script("POST", "/api/generate", Reply(body=deep(levels).encode()))
    result = run_cli("--parser", "ollama", "--llm-url", llm_server.url, "--text", "sit",
                     "--no-history")
    assert result.returncode == 1 and "Traceback" not in result.stderr
    assert "[MOCK PUPPER] stop" in result.stdout
    errors = [l for l in result.stderr.splitlines() if l.startswith("error:")]
    assert len(errors) == 1 and len(errors[0]) <= ERROR_LINE_CHARS + len("error: ")


def test_the_lab_scripts_escape_what_the_model_said(llm_server):
    from tests.conftest import ROOT, subprocess_env
    import subprocess
    import sys

    llm_server.script("POST", "/api/generate", ollama_generate(HOSTILE + "\nSIT"))
    env = subprocess_env(OLLAMA_URL=f"{llm_server.url}/api/generate")
    for script in (["real_llm.py"], ["run_sim_llm_pipeline.py", "--mode", "mock"]):
        result = subprocess.run([sys.executable, *script, "sit"], cwd=ROOT / "llm_lab", env=env,
                                capture_output=True, text=True, timeout=120,
                                stdin=subprocess.DEVNULL)
        assert clean(result.stdout) and clean(result.stderr), (script, result.stdout, result.stderr)
        assert "\\x1b[2J" in result.stdout, (script, result.stdout)
