"""make_parser with the CLI's options, auto's choice and note, and the lab's real_llm.py wrapper."""

from __future__ import annotations

import importlib.util
import subprocess
import sys

import pytest

from pupper_bt import ConfigError, MockParser, ParserError, RuleParser, load_config
from pupper_bt.parsers import make_parser
from pupper_bt.parsers.auto import choose_parser
from pupper_bt.parsers.ollama import OllamaParser
from pupper_bt.parsers.openai_compat import OpenAICompatibleParser
from tests.conftest import ROOT, subprocess_env
from fake_llm_server import (  # noqa: F401
    Reply, free_port, llm_server, ollama_generate, ollama_tags, silent_port,
)

CLI_OPTIONS = dict(prompt_path=None, model=None, url=None, api_key=None, config=None)


def test_offline_parsers_ignore_language_model_options(tmp_path):
    options = dict(prompt_path=str(tmp_path / "nope.txt"), model="m", url="http://x", api_key="k")
    assert isinstance(make_parser("rules", **options), RuleParser)
    assert isinstance(make_parser("mock", **options, config=load_config()), MockParser)
    assert isinstance(make_parser("rules", **CLI_OPTIONS), RuleParser)
    small = load_config().model_copy(update={"max_commands": 3})
    assert make_parser("rules", **options, config=small).max_commands == 3  # config reaches it


def test_llm_parsers_take_the_cli_options(tmp_path, monkeypatch):
    monkeypatch.delenv("OLLAMA_MODEL", raising=False)
    prompt = tmp_path / "prompt.txt"
    prompt.write_text("Only STOP.\n", encoding="utf-8")
    ollama = make_parser("ollama", prompt_path=str(prompt), model="phi3", url="http://h:1",
                         api_key="ignored", config=load_config())
    assert isinstance(ollama, OllamaParser)
    assert (ollama.prompt, ollama.model, ollama.url) == ("Only STOP.", "phi3", "http://h:1/api/generate")
    openai = make_parser("openai", prompt_path=str(prompt), model="m", url="http://h:2/v1",
                         api_key="sk-x", config=None)
    assert isinstance(openai, OpenAICompatibleParser)
    assert (openai.prompt, openai.model, openai.url) == ("Only STOP.", "m", "http://h:2/v1/chat/completions")
    assert openai._headers() == {"Authorization": "Bearer sk-x"}
    default = make_parser("ollama", **CLI_OPTIONS)
    assert default.model == "llama3.2:3b" and default.prompt.startswith("You translate")


def test_a_bad_prompt_path_is_reported_for_llm_parsers(tmp_path, cli_flags):
    with pytest.raises(ConfigError, match="not found: check the --prompt path"):
        make_parser("ollama", prompt_path=str(tmp_path / "missing.txt"))


def test_unknown_parser_name():
    with pytest.raises(ParserError, match="choose one of auto, rules, mock, ollama, openai"):
        make_parser("gpt")


# --- auto --------------------------------------------------------------------------------------

def test_auto_picks_ollama_when_it_answers_with_the_model(llm_server, cli_flags):
    llm_server.script("GET", "/api/tags", ollama_tags("llama3.2:3b", "phi3:mini"))
    parser, note = choose_parser(url=f"{llm_server.url}/api/generate", model="llama3.2:3b")
    assert isinstance(parser, OllamaParser)
    assert note.startswith("parser: ollama (llama3.2:3b at ")
    assert "--parser rules" in note and "\n" not in note
    assert [r.path for r in llm_server.requests] == ["/api/tags"]  # a probe, no generation


def test_auto_accepts_the_latest_tag_for_an_untagged_model(llm_server):
    llm_server.script("GET", "/api/tags", ollama_tags("llama3.2:latest"))
    parser, _ = choose_parser(url=llm_server.url, model="llama3.2")
    assert isinstance(parser, OllamaParser)


def test_auto_falls_back_when_the_model_is_missing(llm_server):
    llm_server.script("GET", "/api/tags", ollama_tags("phi3:mini"))
    parser, note = choose_parser(url=llm_server.url, model="llama3.2:3b")
    assert isinstance(parser, RuleParser)
    assert "`ollama pull llama3.2:3b`" in note and note.startswith("parser: rules")


def test_auto_falls_back_when_nothing_listens():
    url = f"http://127.0.0.1:{free_port()}"
    parser, note = choose_parser(url=url)
    assert isinstance(parser, RuleParser)
    assert note.startswith("parser: rules") and url in note and "connection refused" in note
    assert "ollama serve" in note and "\n" not in note


def test_auto_falls_back_when_the_server_is_not_ollama(llm_server):
    llm_server.script("GET", "/api/tags", Reply(body=b"<html/>", content_type="text/html"))
    parser, note = choose_parser(url=llm_server.url)
    assert isinstance(parser, RuleParser)
    assert "not an Ollama /api/tags answer" in note


def test_auto_probe_gives_up_after_its_short_connect_timeout():
    with silent_port() as port:
        parser, note = choose_parser(url=f"http://127.0.0.1:{port}", probe_connect_timeout_s=0.1)
    assert isinstance(parser, RuleParser)
    assert "no connection within 0.1 s" in note


def test_auto_through_make_parser_is_the_rules_first_cascade(llm_server):
    llm_server.script("GET", "/api/tags", ollama_tags("llama3.2:3b"))
    parser = make_parser("auto", **{**CLI_OPTIONS, "url": llm_server.url, "model": "llama3.2:3b"})
    assert parser.name == "auto" and parser.respond("turn left and sit") == "TURN_LEFT\nSIT"
    assert llm_server.requests == []                  # building it and using the rules: no probe
    model, found = parser.model_for_unverified()
    assert isinstance(model, OllamaParser) and "llama3.2:3b" in found
    parser.model_for_unverified()
    assert [r.path for r in llm_server.requests] == ["/api/tags"]    # probed once, then kept


def test_auto_cascade_without_a_model_says_why():
    parser = make_parser("auto", url=f"http://127.0.0.1:{free_port()}")
    model, why = parser.model_for_unverified()
    assert model is None and "connection refused" in why and "ollama serve" in why


def test_auto_reports_a_users_mistake_instead_of_hiding_it(tmp_path):
    with pytest.raises(ConfigError):
        choose_parser(prompt_path=str(tmp_path / "missing.txt"))
    with pytest.raises(ParserError, match="OLLAMA_URL"):
        choose_parser(url="not a url")


# --- llm_lab/real_llm.py -----------------------------------------------------------------------

def load_lab_module(monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT / "llm_lab"))  # as when run from inside llm_lab/
    spec = importlib.util.spec_from_file_location("real_llm", ROOT / "llm_lab" / "real_llm.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_lab_real_llm_response_uses_the_lab_prompt_and_environment(llm_server, monkeypatch):
    monkeypatch.setenv("OLLAMA_URL", f"{llm_server.url}/api/generate")
    monkeypatch.setenv("OLLAMA_MODEL", "lab-model")
    # The model answers in the schema's JSON; the lab's function gives the handout's form.
    llm_server.script("POST", "/api/generate", ollama_generate('{"commands": ["MOVE_FORWARD", "TURN_LEFT"]}'))
    lab = load_lab_module(monkeypatch)
    raw = lab.real_llm_response("Please move forward and then turn left.")
    assert raw == "MOVE_FORWARD\nTURN_LEFT"
    body = llm_server.requests[0].json
    from pupper_bt import load_config, render_prompt

    lab_prompt = render_prompt((ROOT / "llm_lab" / "llm_prompt.txt").read_text(encoding="utf-8").strip(),
                               load_config(ROOT / "llm_lab" / "commands_config.json"))
    assert "{allowed_commands}" not in lab_prompt and "\nWAVE\n" in lab_prompt
    assert body["prompt"] == lab_prompt + "\n\nUser: Please move forward and then turn left.\nCommands:"
    assert body["model"] == "lab-model"


def test_lab_real_llm_response_raises_a_clear_error_without_a_server(monkeypatch):
    monkeypatch.setenv("OLLAMA_URL", f"http://127.0.0.1:{free_port()}/api/generate")
    with pytest.raises(ParserError, match="connection refused"):
        load_lab_module(monkeypatch).real_llm_response("sit")


def test_lab_real_llm_script_runs_from_inside_llm_lab(llm_server):
    llm_server.script("POST", "/api/generate", ollama_generate("TURN_LEFT\nSIT"))
    result = subprocess.run(
        [sys.executable, "real_llm.py", "turn left and sit"], cwd=ROOT / "llm_lab",
        env=subprocess_env(OLLAMA_URL=llm_server.url), capture_output=True, text=True,
        timeout=60, stdin=subprocess.DEVNULL)
    assert result.returncode == 0, result.stderr
    assert "Validated commands: TURN_LEFT, SIT" in result.stdout
    assert "pupper_bt." not in (ROOT / "llm_lab" / "real_llm.py").read_text()  # public API only


HANDOUT_EXAMPLE = '''
import requests
from pathlib import Path
ROOT = Path(__file__).resolve().parent
PROMPT_PATH = ROOT / "llm_prompt.txt"
def real_llm_response(user_text):
    prompt = PROMPT_PATH.read_text(encoding="utf-8")
    response = requests.post(
        "http://localhost:11434/api/generate",
        json={
            "model": "llama3.2:3b",
            "prompt": prompt + "\\n\\nUser: " + user_text + "\\nCommands:",
            "stream": False,
            "options": { "temperature": 0 }
        },
        timeout=60
    )
    response.raise_for_status()
    return response.json()["response"].strip()
'''


def test_the_handouts_own_real_llm_response_example_sends_no_placeholder(llm_server, tmp_path):
    """The handout's example, verbatim (only its URL aimed at the fake server), beside the lab's
    llm_prompt.txt: the model receives the filled prompt, never {allowed_commands} (issue 18.3)."""
    llm_server.script("POST", "/api/generate", ollama_generate("TURN_LEFT\nSIT"))
    code = HANDOUT_EXAMPLE.replace("http://localhost:11434", llm_server.url)
    import shutil

    shutil.copy(ROOT / "llm_lab" / "llm_prompt.txt", tmp_path / "llm_prompt.txt")   # the lab's file
    script = tmp_path / "real_llm.py"
    script.write_text(code + "\nprint(real_llm_response('Turn left and sit'))\n")
    result = subprocess.run([sys.executable, script.name], cwd=tmp_path, capture_output=True,
                            text=True, timeout=60, env=subprocess_env())
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["TURN_LEFT", "SIT"]
    prompt = llm_server.requests[0].json["prompt"]
    assert "{" + "allowed_commands}" not in prompt and "{" + "phrases}" not in prompt
    assert "\nMOVE_FORWARD\nMOVE_BACKWARD\n" in prompt and "Never answer more than 8 commands" in prompt
