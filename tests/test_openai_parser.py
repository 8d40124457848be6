"""OpenAICompatibleParser against a real HTTP server on 127.0.0.1 speaking /v1/chat/completions."""

from __future__ import annotations

import threading

import pytest

from pupper_bt import ParserError, load_config, sanitize_commands
from pupper_bt.parsers.openai_compat import OpenAICompatibleParser, openai_base_url
from pupper_bt.prompt import load_prompt, render_prompt
from fake_llm_server import Reply, assert_one_line_error, free_port, llm_server, openai_chat  # noqa: F401

CHAT = "/v1/chat/completions"


def parser_for(server, **options) -> OpenAICompatibleParser:
    options.setdefault("model", "gemma")
    options.setdefault("read_timeout_s", 5.0)
    return OpenAICompatibleParser(base_url=f"{server.url}/v1", **options)


def test_request_has_system_prompt_temperature_zero_and_the_schema(llm_server):
    llm_server.script("POST", CHAT, openai_chat('{"commands": ["TURN_LEFT", "SIT"]}'))
    raw = parser_for(llm_server, api_key="sk-test").respond("turn left and sit")
    assert sanitize_commands(raw).names == ["TURN_LEFT", "SIT"]
    (request,) = llm_server.requests
    assert request.path == CHAT
    assert request.headers["authorization"] == "Bearer sk-test"
    body = request.json
    assert body["model"] == "gemma"
    assert body["messages"] == [
        {"role": "system", "content": render_prompt(load_prompt(), load_config())},
        {"role": "user", "content": "turn left and sit"},
    ]
    assert body["temperature"] == 0
    assert body["stream"] is False
    assert body["max_tokens"] > 0
    assert body["response_format"] == {
        "type": "json_schema",
        "json_schema": {"name": "pupper_commands", "strict": True,
                        "schema": load_config().json_schema()},
    }


def test_environment_supplies_base_url_model_and_key(llm_server, monkeypatch):
    monkeypatch.setenv("OPENAI_BASE_URL", f"{llm_server.url}/v1")
    monkeypatch.setenv("OPENAI_MODEL", "qwen")
    monkeypatch.setenv("OPENAI_API_KEY", "sk-env")
    llm_server.script("POST", CHAT, openai_chat("WAVE"))
    assert OpenAICompatibleParser().respond("say hi") == "WAVE"
    request = llm_server.requests[0]
    assert request.json["model"] == "qwen"
    assert request.headers["authorization"] == "Bearer sk-env"


def test_no_key_means_no_authorization_header_and_repr_hides_keys(llm_server, monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    llm_server.script("POST", CHAT, openai_chat("SIT"))
    parser_for(llm_server).respond("sit")
    assert "authorization" not in llm_server.requests[0].headers
    assert "sk-secret" not in repr(parser_for(llm_server, api_key="sk-secret"))


def test_defaults_without_environment(monkeypatch):
    for name in ("OPENAI_BASE_URL", "OPENAI_MODEL", "OPENAI_API_KEY"):
        monkeypatch.delenv(name, raising=False)
    parser = OpenAICompatibleParser()
    assert parser.url == "http://localhost:8000/v1/chat/completions"
    assert parser.model is None


@pytest.mark.parametrize("url, base", [
    ("http://h:8000", "http://h:8000/v1"),
    ("http://h:8000/v1/", "http://h:8000/v1"),
    ("http://h:8000/v1/chat/completions", "http://h:8000/v1"),
    ("https://api.example.org/openai/v1", "https://api.example.org/openai/v1"),
])
def test_base_url_forms(url, base):
    assert openai_base_url(url) == base


def test_a_malformed_base_url_says_what_to_set(cli_flags):
    with pytest.raises(ParserError, match=r"OPENAI_BASE_URL \(or --llm-url\) like http://localhost:8000/v1"):
        OpenAICompatibleParser(base_url="localhost:8000")


def test_model_is_discovered_from_models_when_not_named(llm_server, monkeypatch):
    monkeypatch.delenv("OPENAI_MODEL", raising=False)
    llm_server.script("GET", "/v1/models",
                      Reply(json={"object": "list", "data": [{"id": "/m/gemma.gguf"}]}))
    llm_server.script("POST", CHAT, openai_chat("STAND"))
    parser = OpenAICompatibleParser(base_url=llm_server.url)
    assert parser.respond("stand") == "STAND"
    assert parser.respond("stand") == "STAND"
    paths = [r.path for r in llm_server.requests]
    assert paths == ["/v1/models", CHAT, CHAT]  # listed once, then remembered
    assert llm_server.requests[1].json["model"] == "/m/gemma.gguf"


def test_a_server_listing_no_model_asks_for_one(llm_server, monkeypatch):
    monkeypatch.delenv("OPENAI_MODEL", raising=False)
    llm_server.script("GET", "/v1/models", Reply(json={"data": []}))
    with pytest.raises(ParserError) as info:
        OpenAICompatibleParser(base_url=llm_server.url).respond("x")
    assert_one_line_error(info, "/v1/models", "OPENAI_MODEL")


def test_a_refusal_becomes_a_stop_plan_not_a_crash(llm_server):
    reply = openai_chat(None)
    reply.json["choices"][0]["message"]["refusal"] = "I can't help with that."
    llm_server.script("POST", CHAT, reply)
    raw = parser_for(llm_server).respond("run into the wall")
    assert sanitize_commands(raw).names == ["STOP"]


# --- failures ----------------------------------------------------------------------------------

def test_connection_refused(cli_flags):
    base = f"http://127.0.0.1:{free_port()}/v1"
    with pytest.raises(ParserError) as info:
        OpenAICompatibleParser(base_url=base, model="m").respond("x")
    assert_one_line_error(info, f"{base}/chat/completions", "connection refused",
                          "OPENAI_BASE_URL", "--parser rules")


def test_read_timeout_late_reply_is_not_used(llm_server):
    release = threading.Event()
    llm_server.script("POST", CHAT, Reply(json=openai_chat("MOVE_FORWARD").json, hold=release),
                      openai_chat("SIT"))
    parser = parser_for(llm_server, read_timeout_s=0.3)
    with pytest.raises(ParserError) as info:
        parser.respond("walk")
    assert_one_line_error(info, parser.url, "no complete answer within 0.3 s")
    release.set()
    assert parser.respond("sit") == "SIT"


@pytest.mark.parametrize("status, payload, expected", [
    (401, {"error": {"message": "Incorrect API key provided", "type": "invalid_request_error"}},
     "OPENAI_API_KEY (or --api-key)"),
    (404, {"error": {"message": "The model `gemma` does not exist.", "code": "model_not_found"}},
     "OPENAI_MODEL (or --model)"),
    (404, {"detail": "Not Found"}, "ends with the API prefix"),
    (429, {"error": {"message": "Rate limit reached"}}, "retry"),
    (400, {"error": {"message": "response_format type json_schema is not supported"}},
     "structured output refused"),
    (500, {"error": {"message": "CUDA out of memory"}}, "HTTP 500 server error (CUDA out of memory)"),
    (422, {"detail": [{"msg": "field required", "loc": ["body", "messages"]}]},
     "HTTP 422 (field required)"),
])
def test_http_errors(llm_server, status, payload, expected, cli_flags):
    llm_server.script("POST", CHAT, Reply(status=status, json=payload))
    parser = parser_for(llm_server)
    with pytest.raises(ParserError) as info:
        parser.respond("x")
    assert_one_line_error(info, parser.url, expected)


@pytest.mark.parametrize("reply, expected", [
    (Reply(body=b"not json at all", content_type="text/plain"), "not a JSON object"),
    (Reply(json={"object": "list"}), "no choices[0].message"),
    (Reply(json={"error": {"message": "backend crashed"}}), "backend crashed"),
    (openai_chat(""), "empty answer"),
    (openai_chat("   "), "empty answer"),
    (openai_chat("MOVE_FORWARD\n" * 80_000), "answer too large"),
    (Reply(chunks=[b'{"error": {"message": "stream failed"}}\n']), "stream failed"),
])
def test_bad_answers(llm_server, reply, expected):
    llm_server.script("POST", CHAT, reply)
    parser = parser_for(llm_server)
    with pytest.raises(ParserError) as info:
        parser.respond("x")
    assert_one_line_error(info, parser.url, expected)


def test_falls_back_to_json_object_schema_when_json_schema_is_refused(llm_server):
    """llama-cpp-python's server validates response_format.type against text|json_object and
    answers the OpenAI form with HTTP 500; the parser retries once in its form and keeps it."""
    refusal = Reply(status=500, json={"error": {"message": (
        "1 validation error: {'type': 'literal_error', 'loc': ('body', 'response_format', 'type'),"
        " 'msg': \"Input should be 'text' or 'json_object'\"}")}})
    llm_server.script("POST", CHAT, refusal, openai_chat('{"commands": ["SIT"]}'))
    parser = parser_for(llm_server)
    assert parser.respond("sit") == '{"commands": ["SIT"]}'
    assert parser.respond("sit") == '{"commands": ["SIT"]}'
    formats = [r.json["response_format"] for r in llm_server.requests]
    schema = load_config().json_schema()
    assert formats[0]["type"] == "json_schema"
    assert formats[1:] == [{"type": "json_object", "schema": schema}] * 2


def test_a_server_refusing_both_schema_forms_gets_a_clear_error(llm_server):
    llm_server.script("POST", CHAT, Reply(status=400, json={"error": {
        "message": "response_format is not supported by this model"}}))
    parser = parser_for(llm_server)
    with pytest.raises(ParserError) as info:
        parser.respond("sit")
    assert_one_line_error(info, "structured output refused")
    assert len(llm_server.requests) == 2  # one retry, not a loop
