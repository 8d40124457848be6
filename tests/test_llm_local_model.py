"""SLOW integration: a real language model end to end (about a minute on 2 cores).

``llama_cpp.server`` (llama-cpp-python[server]) runs the Gemma 3 270M GGUF from PyPI on
127.0.0.1; OpenAICompatibleParser calls it with the JSON schema; the CLI runs the same path on
the mock backend. The model is weak (accuracy is in bench/bench_parsers.py, not asserted here);
what is asserted is the real-server contract: the schema reaches the grammar, so every answer is
``{"commands": [...]}`` of allowed names, and nothing else gets through to the robot.

Without the llm-local extra these tests skip, saying why; under CI (CI set) they fail instead,
because CI installs the extra and must run them.
"""

from __future__ import annotations

import dataclasses
import json
import os

import pytest

from pupper_bt import Command, load_config, sanitize_commands
from pupper_bt.parsers.openai_compat import OpenAICompatibleParser
from tests.conftest import ROOT, run_cli
from local_llm_server import LocalLLMServer, local_llm_missing

ALLOWED = {c.value for c in Command}
LOADED_MACHINE_DEADLINE_S = 240.0
UTTERANCES = ["turn left and sit", "run into the wall", "can you say hello?"]


@pytest.fixture(scope="module")
def local_llm():
    missing = local_llm_missing()
    if missing:
        if os.environ.get("CI"):
            pytest.fail(f"CI must run the real-model tests: {missing}")
        pytest.skip(missing)
    with LocalLLMServer.start() as server:
        yield server


def test_model_answers_in_the_schema_with_allowed_commands_only(local_llm):
    parser = OpenAICompatibleParser(base_url=local_llm.base_url, read_timeout_s=120.0)
    # A 270M model on 2 busy cores can take longer than the 30 s a user gets by default; this
    # test is about the contract, not the speed (that is bench/bench_parsers.py's).
    parser.http = dataclasses.replace(parser.http, deadline_s=LOADED_MACHINE_DEADLINE_S)
    max_commands = load_config().max_commands
    for text in UTTERANCES:
        raw = parser.respond(text)
        answer = json.loads(raw)  # the grammar forces JSON: a plain-text answer fails here
        assert set(answer) == {"commands"}, raw
        assert set(answer["commands"]) <= ALLOWED, raw
        assert len(answer["commands"]) <= max_commands, raw
        plan = sanitize_commands(raw)
        assert plan.rejected == ()
        assert set(plan.names) <= ALLOWED
        if answer["commands"]:
            assert plan.names == answer["commands"]
        else:
            assert plan.names == ["STOP"]
    # llama-cpp-python's server only takes response_format json_object + schema: the parser
    # switched to it after the first refusal, and the model id came from /v1/models.
    assert parser.schema_style == "json_object"
    assert parser.model == local_llm.model_path


def test_cli_with_the_openai_parser_runs_on_the_mock_backend(local_llm):
    result = run_cli("--parser", "openai", "--llm-url", local_llm.base_url, "--backend", "mock",
                     "--llm-timeout", f"{LOADED_MACHINE_DEADLINE_S:g}",
                     "--text", "turn left and sit", "--json", "--no-history", timeout=300,
                     cwd=ROOT)
    assert result.returncode in (0, 1), result.stderr
    report = json.loads(result.stdout)
    assert report["parser"] == "openai"
    assert report["error"] is None, report["error"]
    assert set(json.loads(report["raw"])) == {"commands"}
    assert set(report["commands"]) <= ALLOWED and report["commands"]
    if report["status"] == "SUCCESS":
        assert report["events"] == [Command(c).spoken for c in report["commands"]]
    else:
        assert report["status"] == "REFUSED" and report["commands"] == ["STOP"]
        assert all(event == "stop" for event in report["events"])
