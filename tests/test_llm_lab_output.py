"""The model's answer the handout's way (issue 11, item 4): one command per line from
real_llm_response(), "LLM output: TURN_LEFT, SIT" in the lab scripts, the raw JSON kept in the
record and shown with --verbose. A real HTTP server on 127.0.0.1 plays Ollama."""

from __future__ import annotations

import json
import subprocess
import sys

from tests.conftest import ROOT, subprocess_env
from fake_llm_server import llm_server, ollama_generate  # noqa: F401

LAB = ROOT / "llm_lab"
ANSWER = '{"commands": ["TURN_LEFT", "SIT"]}'


def lab(script, *args, url, history):
    env = subprocess_env(OLLAMA_URL=f"{url}/api/generate", PUPPER_BT_HISTORY=str(history))
    env.pop("PYTHONPATH")
    return subprocess.run([sys.executable, script, *args], cwd=LAB, env=env, capture_output=True,
                          text=True, timeout=60, stdin=subprocess.DEVNULL)


def test_sim_pipeline_prints_the_commands_not_the_json(llm_server, tmp_path):
    llm_server.script("POST", "/api/generate", ollama_generate(ANSWER))
    history = tmp_path / "history.jsonl"
    result = lab("run_sim_llm_pipeline.py", "--mode", "mock", "Turn left and sit", url=llm_server.url,
                 history=history)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert "LLM output: TURN_LEFT, SIT" in lines and "Validated commands: TURN_LEFT, SIT" in lines
    assert not any(line.startswith("Raw LLM text") for line in lines)
    record = json.loads(history.read_text().splitlines()[-1])
    assert json.loads(record["raw"]) == {"commands": ["TURN_LEFT", "SIT"]}   # the model's own text


def test_verbose_shows_the_models_raw_text(llm_server, tmp_path):
    llm_server.script("POST", "/api/generate", ollama_generate(ANSWER))
    result = lab("run_sim_llm_pipeline.py", "--mode", "mock", "--verbose", "Turn left and sit",
                 url=llm_server.url, history=tmp_path / "h.jsonl")
    assert f"Raw LLM text: {ANSWER}" in result.stdout.splitlines()
    assert "LLM output: TURN_LEFT, SIT" in result.stdout.splitlines()


def test_real_llm_script_prints_the_handouts_columns(llm_server, tmp_path):
    llm_server.script("POST", "/api/generate", ollama_generate(ANSWER))
    result = lab("real_llm.py", "--verbose", "turn left and sit", url=llm_server.url, history=tmp_path / "h")
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == [f"Raw model text: {ANSWER}", "LLM output: TURN_LEFT, SIT",
                                          "Validated commands: TURN_LEFT, SIT"]


def test_a_json_answer_with_a_stranger_is_still_refused(llm_server, tmp_path):
    llm_server.script("POST", "/api/generate", ollama_generate('{"commands": ["TURN_LEFT", "jump"]}'))
    result = lab("run_sim_llm_pipeline.py", "--mode", "mock", "turn left and jump", url=llm_server.url,
                 history=tmp_path / "h.jsonl")
    assert "LLM output: TURN_LEFT, jump" in result.stdout
    assert "Validated commands: STOP  (refused: " in result.stdout
    assert "[MOCK PUPPER] turn left" not in result.stdout


def test_real_llm_response_without_a_server_is_one_line(tmp_path):
    from fake_llm_server import free_port

    env = subprocess_env(OLLAMA_URL=f"http://127.0.0.1:{free_port()}/api/generate")
    env.pop("PYTHONPATH")
    code = "from real_llm import real_llm_response; print(real_llm_response('Turn left and sit'))"
    result = subprocess.run([sys.executable, "-c", code], cwd=LAB, env=env, capture_output=True,
                            text=True, timeout=60, stdin=subprocess.DEVNULL)
    assert result.returncode == 1 and result.stdout == ""
    assert result.stderr.count("\n") == 1 and result.stderr.startswith("error: ")
    assert "connection refused" in result.stderr and "Traceback" not in result.stderr
