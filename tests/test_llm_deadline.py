"""One total deadline per language-model request, against a real server on 127.0.0.1 that trickles
its answer a byte at a time (each byte far inside the read timeout)."""

from __future__ import annotations

import dataclasses
import json
import threading

import pytest

from pupper_bt import OllamaParser, ParserError
from pupper_bt.parsers.http_client import DEFAULT_DEADLINE_S, HttpJsonClient, default_deadline_s
from tests.conftest import run_cli, subprocess_env
from tests.fake_llm_server import Reply, llm_server, ollama_generate  # noqa: F401 (fixture)

ANSWER = json.dumps({"response": "MOVE_FORWARD", "done": True}).encode()  # 43 bytes


def parser_for(server, **http) -> OllamaParser:
    parser = OllamaParser(url=f"{server.url}/api/generate")
    parser.http = dataclasses.replace(parser.http, **http)
    return parser


def test_the_default_deadline_is_at_most_30_s_and_the_environment_sets_it(monkeypatch):
    monkeypatch.delenv("PUPPER_LLM_TIMEOUT", raising=False)
    assert default_deadline_s() == DEFAULT_DEADLINE_S <= 30
    assert OllamaParser().http.total_s <= 30
    monkeypatch.setenv("PUPPER_LLM_TIMEOUT", "4.5")
    assert OllamaParser().http.total_s == 4.5
    monkeypatch.setenv("PUPPER_LLM_TIMEOUT", "soon")
    assert default_deadline_s() == DEFAULT_DEADLINE_S


def test_a_trickling_answer_is_cut_off_at_the_deadline(llm_server):
    # 43 bytes at 0.1 s each: 4.3 s to send; every byte 50x inside the 5 s read timeout.
    llm_server.script("POST", "/api/generate", Reply(body=ANSWER, trickle_s=0.1))
    parser = parser_for(llm_server, deadline_s=0.6, read_timeout_s=5.0)
    with pytest.raises(ParserError) as info:
        parser.respond("go")
    message = str(info.value)
    assert "no complete answer within 0.6 s" in message and "late answer is ignored" in message
    assert "\n" not in message
    # It gave up before the answer was complete, however busy the machine (the bench has how
    # soon after the deadline): the server was still trickling.
    assert llm_server.trickles_completed == 0


def test_the_worker_stops_reading_once_abandoned(llm_server):
    llm_server.script("POST", "/api/generate", Reply(body=ANSWER * 4, trickle_s=0.05))
    with pytest.raises(ParserError):
        parser_for(llm_server, deadline_s=0.3).respond("go")
    # The client shut its socket: the server's writes fail and the trickle never completes.
    for _ in range(600):  # the worker notices the shut socket at its next read (bounded wait)
        if not any(t.name == "pupper_bt-http" for t in threading.enumerate()):
            break
        threading.Event().wait(0.05)
    assert not any(t.name == "pupper_bt-http" for t in threading.enumerate())
    assert llm_server.trickles_completed == 0


def test_progress_is_reported_once_while_waiting(llm_server):
    release = threading.Event()
    reply = ollama_generate("SIT")
    reply.hold = release
    llm_server.script("POST", "/api/generate", reply, ollama_generate("SIT"))
    messages: list[str] = []

    def waiting(message: str) -> None:
        messages.append(message)
        release.set()  # answer as soon as the progress line is out

    parser = parser_for(llm_server, deadline_s=5.0, progress_after_s=0.2, on_waiting=waiting)
    assert parser.respond("sit") == "SIT"
    assert len(messages) == 1 and "still waiting for Ollama" in messages[0]
    assert "gives up at 5 s" in messages[0]
    messages.clear()
    assert parser.respond("sit") == "SIT"  # a prompt answer: no progress line
    assert messages == []


def test_a_reply_after_the_deadline_is_never_used(llm_server):
    release = threading.Event()
    late = ollama_generate("MOVE_FORWARD")
    late.hold = release
    llm_server.script("POST", "/api/generate", late, ollama_generate("SIT"))
    parser = parser_for(llm_server, deadline_s=0.3)
    with pytest.raises(ParserError, match="within 0.3 s"):
        parser.respond("go")
    release.set()
    assert parser.respond("sit") == "SIT"


def test_an_inline_client_on_a_fake_clock_keeps_its_deadline_checks():
    """On simulated time (which cannot wait for a thread) the exchange runs inline."""
    from pupper_bt import FakeClock

    client = HttpJsonClient(service="x", setting="X", start_hint="start x", clock=FakeClock())
    assert isinstance(client.clock, FakeClock) and client.total_s == DEFAULT_DEADLINE_S


def test_cli_llm_timeout_flag_and_progress_line(llm_server):
    llm_server.script("POST", "/api/generate", Reply(body=ANSWER, trickle_s=0.5))  # 21 s
    result = run_cli("--parser", "ollama", "--llm-url", llm_server.url, "--text", "go",
                     "--no-history", env=subprocess_env(PUPPER_LLM_TIMEOUT="3"), timeout=120)
    assert result.returncode == 1, result.stderr
    assert "[MOCK PUPPER] move forward" not in result.stdout
    assert "still waiting for Ollama" in result.stderr and "within 3 s" in result.stderr
    assert llm_server.trickles_completed == 0   # it gave up on the answer, however slow its start
    flag = run_cli("--parser", "ollama", "--llm-url", llm_server.url, "--text", "go",
                   "--no-history", "--llm-timeout", "0.5", timeout=60)
    assert flag.returncode == 1 and "within 0.5 s" in flag.stderr
    assert "still waiting" not in flag.stderr  # no progress line before 2 s


@pytest.mark.parametrize("value", ["0", "-1", "soon", "nan"])
def test_cli_rejects_a_bad_llm_timeout(value):
    result = run_cli("--text", "sit", "--no-history", "--llm-timeout", value)
    assert result.returncode == 2 and "--llm-timeout" in result.stderr
    env = run_cli("--text", "sit", "--parser", "ollama", "--no-history",
                  env=subprocess_env(PUPPER_LLM_TIMEOUT=value))
    assert env.returncode == 2 and "PUPPER_LLM_TIMEOUT" in env.stderr
    assert env.stderr.count("\n") == 1
