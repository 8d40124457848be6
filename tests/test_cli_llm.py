"""The CLI with language-model parsers, as a user runs it (a subprocess)."""

from __future__ import annotations

import json
import re


from pupper_bt.clock import MonotonicClock
from pupper_bt.parsers.http_client import DEFAULT_DEADLINE_S
from tests.conftest import run_cli, subprocess_env
from fake_llm_server import free_port, llm_server, ollama_generate, ollama_tags  # noqa: F401

MOTION = re.compile(r"\[MOCK PUPPER\] (stand|move|turn|sit|wave)")


def test_ollama_with_no_server_fails_fast_and_clearly_without_motion():
    url = f"http://127.0.0.1:{free_port()}/api/generate"
    clock = MonotonicClock()
    started = clock.now()
    result = run_cli("--parser", "ollama", "--text", "turn left and sit", "--no-history",
                     env=subprocess_env(OLLAMA_URL=url), timeout=30)
    elapsed_s = clock.now() - started
    assert result.returncode != 0
    # No hang: it did not wait out the model's deadline (start-up alone takes seconds at load).
    assert elapsed_s < DEFAULT_DEADLINE_S, f"took {elapsed_s:.1f} s"
    assert url in result.stderr and "connection refused" in result.stderr
    assert not MOTION.search(result.stdout + result.stderr)


def test_ollama_with_no_server_json_output_is_a_refused_stop_plan():
    url = f"http://127.0.0.1:{free_port()}/api/generate"
    result = run_cli("--parser", "ollama", "--text", "turn left and sit", "--json", "--no-history",
                     env=subprocess_env(OLLAMA_URL=url), timeout=30)
    assert result.returncode == 1
    report = json.loads(result.stdout)
    assert report["commands"] == ["STOP"]
    assert report["parser"] == "ollama"
    assert not any(MOTION.search(f"[MOCK PUPPER] {e}") for e in map(str, report["events"]))


def test_ollama_flags_reach_the_server_and_the_plan_runs(llm_server, tmp_path):
    prompt = tmp_path / "prompt.txt"
    prompt.write_text("Answer TURN_LEFT then SIT.\n", encoding="utf-8")
    llm_server.script("POST", "/api/generate", ollama_generate('{"commands":["TURN_LEFT","SIT"]}'))
    result = run_cli("--parser", "ollama", "--llm-url", llm_server.url, "--model", "cli-model",
                     "--prompt", str(prompt), "--text", "turn left and sit", "--no-history",
                     timeout=30)
    assert result.returncode == 0, result.stderr
    assert "[MOCK PUPPER] turn left" in result.stdout and "[MOCK PUPPER] sit" in result.stdout
    body = llm_server.requests[-1].json
    assert body["model"] == "cli-model"
    assert body["prompt"] == "Answer TURN_LEFT then SIT.\n\nUser: turn left and sit\nCommands:"


def test_auto_answers_a_verified_request_with_the_rules_and_never_asks_the_model(llm_server):
    llm_server.script("GET", "/api/tags", ollama_tags("llama3.2:3b"))
    llm_server.script("POST", "/api/generate", ollama_generate("MOVE_FORWARD"))
    result = run_cli("--text", "say hello", "--no-history", "--json",
                     env=subprocess_env(OLLAMA_URL=llm_server.url, OLLAMA_MODEL="llama3.2:3b"))
    assert result.returncode == 0, result.stderr
    assert "parser: rules (verified reading" in result.stderr
    record = json.loads(result.stdout)
    assert record["stage"] == "rules" and record["events"] == ["wave"]
    assert llm_server.requests == []


def test_auto_sends_only_an_unverified_request_to_the_model_and_never_runs_it_silently(llm_server):
    llm_server.script("GET", "/api/tags", ollama_tags("llama3.2:3b"))
    llm_server.script("POST", "/api/generate", ollama_generate("MOVE_FORWARD"))
    result = run_cli("--text", "scoot forth a smidge", "--no-history", "--json",
                     env=subprocess_env(OLLAMA_URL=llm_server.url, OLLAMA_MODEL="llama3.2:3b"))
    assert result.returncode == 1, result.stderr
    assert "parser: ollama" in result.stderr and "needs confirmation" in result.stderr
    record = json.loads(result.stdout)
    assert record["status"] == "REFUSED" and record["events"] == ["stop"]
    assert record["stage"] == "ollama" and record["verified"] is False
    assert record["model_plan"] == ["MOVE_FORWARD"] and record["confirmation"] == "not asked"
    assert [r.path for r in llm_server.requests] == ["/api/tags", "/api/generate"]
    allowed = run_cli("--text", "scoot forth a smidge", "--no-history", "--allow-unverified",
                      env=subprocess_env(OLLAMA_URL=llm_server.url, OLLAMA_MODEL="llama3.2:3b"))
    assert allowed.returncode == 0 and "[MOCK PUPPER] move forward" in allowed.stdout


def test_auto_without_ollama_falls_back_to_rules_and_says_so():
    result = run_cli("--text", "turn left and sit", "--no-history",
                     env=subprocess_env(OLLAMA_URL=f"http://127.0.0.1:{free_port()}"))
    assert "parser: rules" in result.stderr
    assert result.returncode == 0, result.stderr
