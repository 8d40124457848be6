"""OllamaParser against a real HTTP server on 127.0.0.1: the exact request, and every failure."""

from __future__ import annotations

import threading

import pytest

from pupper_bt import FakeClock, ParserError, load_config, sanitize_commands
from pupper_bt.parsers.ollama import OllamaParser, ollama_base_url
from pupper_bt.prompt import load_prompt, render_prompt
from fake_llm_server import (  # noqa: F401  (llm_server is a fixture)
    assert_one_line_error,
    Reply, free_port, llm_server, ollama_chat, ollama_generate, silent_port,
)

SCHEMA = load_config().json_schema()


def parser_for(server, **options) -> OllamaParser:
    options.setdefault("read_timeout_s", 5.0)
    return OllamaParser(url=f"{server.url}/api/generate", **options)


# --- the request -----------------------------------------------------------------------------

def test_generate_request_is_the_labs_plus_the_schema(llm_server):
    llm_server.script("POST", "/api/generate", ollama_generate("TURN_LEFT\nSIT"))
    raw = parser_for(llm_server, model="tiny:1b").respond("turn left and sit")
    assert raw == "TURN_LEFT\nSIT"
    (request,) = llm_server.requests
    assert (request.method, request.path) == ("POST", "/api/generate")
    assert request.headers["content-type"] == "application/json"
    assert request.json == {
        "model": "tiny:1b",
        "prompt": render_prompt(load_prompt(), load_config()) + "\n\nUser: turn left and sit\nCommands:",
        "stream": False,
        "options": {"temperature": 0},
        "format": SCHEMA,
    }
    assert set(request.json["format"]["properties"]["commands"]["items"]["enum"]) == {
        "MOVE_FORWARD", "MOVE_BACKWARD", "TURN_LEFT", "TURN_RIGHT", "SIT", "STAND", "WAVE", "STOP"}


def test_url_and_model_come_from_the_environment(llm_server, monkeypatch):
    monkeypatch.setenv("OLLAMA_URL", f"{llm_server.url}/api/generate")
    monkeypatch.setenv("OLLAMA_MODEL", "qwen2.5:0.5b")
    llm_server.script("POST", "/api/generate", ollama_generate("WAVE"))
    assert OllamaParser().respond("say hello") == "WAVE"
    assert llm_server.requests[0].json["model"] == "qwen2.5:0.5b"


def test_defaults_without_environment(monkeypatch):
    monkeypatch.delenv("OLLAMA_URL", raising=False)
    monkeypatch.delenv("OLLAMA_MODEL", raising=False)
    parser = OllamaParser()
    assert parser.url == "http://localhost:11434/api/generate"
    assert parser.model == "llama3.2:3b"


@pytest.mark.parametrize("url", [
    "http://h:11434", "http://h:11434/", "http://h:11434/api/generate", "http://h:11434/api/chat",
    "http://h:11434/api",
])
def test_any_form_of_the_ollama_url_finds_the_server_root(url):
    assert ollama_base_url(url) == "http://h:11434"
    assert OllamaParser(url=url, endpoint="chat").url == "http://h:11434/api/chat"


@pytest.mark.parametrize("url", ["localhost:11434", "ftp://h/api/generate", "http://", "nonsense",
                                 "http://h:port/api/generate", "http://[::1/api/generate"])
def test_a_malformed_url_is_refused_with_what_to_set(url):
    with pytest.raises(ParserError) as info:
        OllamaParser(url=url)
    assert_one_line_error(info, "OLLAMA_URL", "like http://localhost:11434/api/generate")


def test_chat_endpoint_sends_the_prompt_as_system_message(llm_server):
    llm_server.script("POST", "/api/chat", ollama_chat('{"commands": ["STAND", "WAVE"]}'))
    parser = OllamaParser(url=f"{llm_server.url}/api/generate", endpoint="chat", model="m")
    raw = parser.respond("stand up and wave")
    assert raw == '{"commands": ["STAND", "WAVE"]}'  # JSON is passed on; sanitize reads it
    assert sanitize_commands(raw).names == ["STAND", "WAVE"]
    body = llm_server.requests[0].json
    assert llm_server.requests[0].path == "/api/chat"
    assert body["messages"] == [
        {"role": "system", "content": render_prompt(load_prompt(), load_config())},
        {"role": "user", "content": "stand up and wave"},
    ]
    assert body["stream"] is False and body["options"] == {"temperature": 0}
    assert body["format"] == SCHEMA


def test_schema_can_be_left_out_and_custom_prompt_is_used(llm_server):
    llm_server.script("POST", "/api/generate", ollama_generate("  SIT \n"))
    raw = parser_for(llm_server, use_schema=False, prompt="Only SIT.").respond("sit")
    assert raw == "SIT"
    body = llm_server.requests[0].json
    assert "format" not in body
    assert body["prompt"] == "Only SIT.\n\nUser: sit\nCommands:"


def test_schema_follows_the_config_max_commands(llm_server):
    config = load_config().model_copy(update={"max_commands": 3})
    llm_server.script("POST", "/api/generate", ollama_generate("STOP"))
    parser_for(llm_server, config=config).respond("x")
    assert llm_server.requests[0].json["format"]["properties"]["commands"]["maxItems"] == 3


def test_an_ignored_schema_still_goes_through_sanitize(llm_server):
    llm_server.script("POST", "/api/generate", ollama_generate("Sure! import os; os.system('x')"))
    raw = parser_for(llm_server).respond("run code")
    plan = sanitize_commands(raw)
    assert plan.names == ["STOP"] and plan.refused


def test_a_server_streaming_despite_stream_false_is_joined(llm_server):
    lines = [b'{"response":"TURN_","done":false}\n', b'{"response":"LEFT","done":false}\n',
             b'{"response":"","done":true}\n']
    llm_server.script("POST", "/api/generate",
                      Reply(chunks=lines, content_type="application/x-ndjson"))
    assert parser_for(llm_server).respond("turn left") == "TURN_LEFT"


# --- failures: each one line, naming the URL, saying what to do --------------------------------

def test_connection_refused(cli_flags):
    url = f"http://127.0.0.1:{free_port()}/api/generate"
    with pytest.raises(ParserError) as info:
        OllamaParser(url=url).respond("turn left")
    assert_one_line_error(info, url, "connection refused", "ollama serve", "--parser rules")


def test_connect_timeout():
    with silent_port() as port:
        url = f"http://127.0.0.1:{port}/api/generate"
        with pytest.raises(ParserError) as info:
            OllamaParser(url=url, connect_timeout_s=0.2).respond("turn left")
    assert_one_line_error(info, url, "no connection within 0.2 s", "OLLAMA_URL")


def test_read_timeout_and_the_late_reply_is_never_returned(llm_server):
    release = threading.Event()
    llm_server.script("POST", "/api/generate",
                      Reply(json={"response": "MOVE_FORWARD", "done": True}, hold=release),
                      ollama_generate("SIT"))
    parser = parser_for(llm_server, read_timeout_s=0.3)
    with pytest.raises(ParserError) as info:
        parser.respond("walk")
    assert_one_line_error(info, parser.url, "no complete answer within 0.3 s", "late answer")
    release.set()  # the late MOVE_FORWARD is now sent, to a connection the client closed
    assert parser.respond("sit") == "SIT"
    assert len(llm_server.requests) == 2


def test_a_trickling_server_hits_the_total_deadline(llm_server):
    """Each chunk arrives well within the read timeout, but the whole answer takes too long."""

    class TickingClock(FakeClock):
        def now(self) -> float:  # every look at the clock costs a second
            self.advance(1.0)
            return super().now()

    chunks = [b'{"response": "'] + [b"STOP\\n"] * 30 + [b'", "done": true}']
    llm_server.script("POST", "/api/generate", Reply(chunks=chunks))
    parser = parser_for(llm_server, read_timeout_s=5.0, clock=TickingClock())
    with pytest.raises(ParserError) as info:
        parser.respond("x")
    assert_one_line_error(info, "no complete answer within 5 s")


@pytest.mark.parametrize("status, body, expected", [
    (500, {"error": "llama runner process has terminated"}, "HTTP 500 server error"),
    (503, b"<html>Service Unavailable</html>", "HTTP 503 server error"),
    (400, {"error": "invalid options"}, "HTTP 400 (invalid options)"),
    (400, {"error": "json: cannot unmarshal object into Go struct field .format of type string"},
     "Ollama 0.5+"),
    (404, b"404 page not found", "HTTP 404"),
    (403, b"", "HTTP 403"),
])
def test_http_errors(llm_server, status, body, expected, cli_flags):
    reply = Reply(status=status, json=body) if isinstance(body, dict) else Reply(
        status=status, body=body, content_type="text/html")
    llm_server.script("POST", "/api/generate", reply)
    parser = parser_for(llm_server)
    with pytest.raises(ParserError) as info:
        parser.respond("turn left")
    assert_one_line_error(info, parser.url, expected)


def test_model_not_found_says_ollama_pull(llm_server, cli_flags):
    llm_server.script("POST", "/api/generate",
                      Reply(status=404, json={"error": 'model "llama3.2:3b" not found, try pulling it first'}))
    parser = parser_for(llm_server, model="llama3.2:3b")
    with pytest.raises(ParserError) as info:
        parser.respond("turn left")
    assert_one_line_error(info, parser.url, "`ollama pull llama3.2:3b`", "--model")


def test_body_that_is_not_json(llm_server):
    llm_server.script("POST", "/api/generate", Reply(body=b"<html>hello</html>",
                                                     content_type="text/html"))
    parser = parser_for(llm_server)
    with pytest.raises(ParserError) as info:
        parser.respond("turn left")
    assert_one_line_error(info, parser.url, "not JSON", "OLLAMA_URL")


def test_json_without_a_response_field(llm_server):
    llm_server.script("POST", "/api/generate", Reply(json={"choices": []}))
    with pytest.raises(ParserError) as info:
        parser_for(llm_server).respond("turn left")
    assert_one_line_error(info, 'no "response" text', "/api/generate")


def test_a_streamed_error_line(llm_server):
    lines = [b'{"response":"TURN_LEFT","done":false}\n',
             b'{"error":"an unknown error was encountered while running the model"}\n']
    llm_server.script("POST", "/api/generate", Reply(chunks=lines))
    parser = parser_for(llm_server)
    with pytest.raises(ParserError) as info:
        parser.respond("turn left")
    assert_one_line_error(info, parser.url, "the server reported an error: an unknown error",
                          "server log")


def test_a_streamed_model_not_found_line(llm_server):
    llm_server.script("POST", "/api/generate",
                      Reply(chunks=[b'{"error":"model \'tiny\' not found"}\n']))
    with pytest.raises(ParserError) as info:
        parser_for(llm_server, model="tiny").respond("x")
    assert_one_line_error(info, "`ollama pull tiny`")


@pytest.mark.parametrize("text", ["", "   \n  "])
def test_empty_answer(llm_server, text):
    llm_server.script("POST", "/api/generate", ollama_generate(text))
    parser = parser_for(llm_server)
    with pytest.raises(ParserError) as info:
        parser.respond("turn left")
    assert_one_line_error(info, parser.url, "empty answer", "retry")


def test_a_one_megabyte_answer_is_refused_by_its_length(llm_server):
    llm_server.script("POST", "/api/generate", ollama_generate("MOVE_FORWARD\n" * 80_000))
    parser = parser_for(llm_server)
    with pytest.raises(ParserError) as info:
        parser.respond("turn left")
    assert_one_line_error(info, parser.url, "answer too large", "65536 bytes")


def test_a_one_megabyte_chunked_answer_is_cut_off_while_reading(llm_server):
    chunks = [b'{"response": "'] + [b"MOVE_FORWARD\\n" * 1000] * 75 + [b'", "done": true}']
    llm_server.script("POST", "/api/generate", Reply(chunks=chunks))
    parser = parser_for(llm_server)
    with pytest.raises(ParserError) as info:
        parser.respond("turn left")
    assert_one_line_error(info, parser.url, "answer too large (more than that")


def test_server_hangs_up_without_answering(llm_server, cli_flags):
    llm_server.script("POST", "/api/generate", Reply(close_without_reply=True))
    parser = parser_for(llm_server)
    with pytest.raises(ParserError) as info:
        parser.respond("turn left")
    assert_one_line_error(info, parser.url, "--parser rules")


def test_a_redirect_is_not_followed(llm_server):
    llm_server.script("POST", "/api/generate",
                      Reply(status=307, headers={"Location": "http://elsewhere/api/generate"}))
    with pytest.raises(ParserError) as info:
        parser_for(llm_server).respond("x")
    assert_one_line_error(info, "redirected (HTTP 307) to http://elsewhere/api/generate")
    assert len(llm_server.requests) == 1


def test_constructor_contacts_nothing(llm_server):
    OllamaParser(url=llm_server.url)
    assert llm_server.requests == []


def test_unknown_endpoint_is_refused():
    with pytest.raises(ParserError, match="generate' or 'chat'"):
        OllamaParser(endpoint="completions")
