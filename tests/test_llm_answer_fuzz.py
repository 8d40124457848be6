"""Whatever a server sends back, the LLM parsers return a string or raise ParserError: nothing else.

Fuzzed at the parsing seam (the bytes a server returned, with its status), so hundreds of
bodies run in a second; the HTTP path itself is covered against a real server elsewhere.
"""

from __future__ import annotations

import json

from hypothesis import given, settings, strategies as st

from pupper_bt import ParserError, sanitize_commands
from pupper_bt.parsers.http_client import HttpReply
from pupper_bt.parsers.ollama import OllamaParser
from pupper_bt.parsers.openai_compat import OpenAICompatibleParser

KEYS = st.sampled_from(["response", "message", "content", "choices", "error", "detail", "done",
                        "commands", "role", "refusal", "finish_reason", "x"])
JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(max_size=20),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(KEYS, inner, max_size=4),
    max_leaves=12,
)
BODIES = st.one_of(
    st.binary(max_size=200),
    JSON.map(lambda v: json.dumps(v).encode()),
    st.lists(JSON.map(json.dumps), min_size=1, max_size=4).map(lambda ls: "\n".join(ls).encode()),
)
STATUS = st.sampled_from([200, 200, 200, 400, 401, 404, 422, 429, 500, 503])

OLLAMA = OllamaParser(url="http://127.0.0.1:9")
OLLAMA_CHAT = OllamaParser(url="http://127.0.0.1:9", endpoint="chat")
OPENAI = OpenAICompatibleParser(base_url="http://127.0.0.1:9/v1", model="m")


def outcome(parser, status: int, body: bytes) -> str | None:
    reply = HttpReply(parser.url, status, body, False)
    try:
        if isinstance(parser, OpenAICompatibleParser):
            return parser._answer(reply, "m")
        return parser._answer(reply)
    except ParserError as exc:
        message = str(exc)
        assert "\n" not in message and parser.url in message
        return None


@settings(max_examples=300, deadline=None)
@given(status=STATUS, body=BODIES)
def test_any_answer_is_a_string_or_a_one_line_parser_error(status, body):
    for parser in (OLLAMA, OLLAMA_CHAT, OPENAI):
        raw = outcome(parser, status, body)
        if raw is not None:
            assert status < 400 and raw == raw.strip() and raw
            plan = sanitize_commands(raw)  # and whatever it is, the gate holds
            assert plan.commands
