"""A real HTTP server on 127.0.0.1, scripted per test, speaking Ollama's and OpenAI's API shapes.

No Ollama binary can be installed here, so the HTTP clients are tested against this: a real
``ThreadingHTTPServer`` in a thread, answering each request from a per-path queue of scripted
:class:`Reply` objects and recording every request it got, so tests can assert exactly what the
client sent. Replies can be held back until released (a reply that comes after the client gave
up), trickled in chunks, oversized, malformed, or cut off.

    def test_x(llm_server):
        llm_server.script("POST", "/api/generate", ollama_generate("TURN_LEFT\\nSIT"))
        ...
        assert llm_server.requests[0].json["stream"] is False
"""

from __future__ import annotations

import json
import socket
import threading
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

import pytest

__all__ = [
    "FakeLLMServer", "Reply", "Recorded", "llm_server", "ollama_generate", "ollama_chat",
    "ollama_tags", "openai_chat", "free_port", "silent_port",
]

# How long a held reply waits for release before giving up (a test that forgets to release).
_HOLD_LIMIT_S = 10.0


@dataclass
class Reply:
    """One scripted answer. ``json`` or ``body`` is the payload; ``chunks`` sends it chunked."""

    status: int = 200
    json: Any = None
    body: bytes | None = None
    content_type: str = "application/json"
    chunks: list[bytes] | None = None  # Transfer-Encoding: chunked, no Content-Length
    hold: threading.Event | None = None  # wait for this before answering
    close_without_reply: bool = False
    headers: dict[str, str] = field(default_factory=dict)
    trickle_s: float = 0.0  # > 0: send the body one byte at a time, this long apart

    def payload(self) -> bytes:
        if self.body is not None:
            return self.body
        if self.json is not None:
            return json.dumps(self.json).encode()
        return b""


@dataclass(frozen=True)
class Recorded:
    """A request the server received."""

    method: str
    path: str
    headers: dict[str, str]
    body: bytes

    @property
    def json(self) -> Any:
        return json.loads(self.body) if self.body else None


def ollama_generate(text: str, model: str = "llama3.2:3b") -> Reply:
    return Reply(json={"model": model, "created_at": "2025-01-01T00:00:00Z", "response": text,
                       "done": True, "done_reason": "stop"})


def ollama_chat(text: str, model: str = "llama3.2:3b") -> Reply:
    return Reply(json={"model": model, "created_at": "2025-01-01T00:00:00Z",
                       "message": {"role": "assistant", "content": text}, "done": True})


def ollama_tags(*names: str) -> Reply:
    return Reply(json={"models": [{"name": n, "model": n, "size": 2019393189} for n in names]})


def openai_chat(text: str | None, model: str = "local", finish_reason: str = "stop") -> Reply:
    return Reply(json={
        "id": "chatcmpl-1", "object": "chat.completion", "created": 0, "model": model,
        "choices": [{"index": 0, "message": {"role": "assistant", "content": text},
                     "finish_reason": finish_reason}],
        "usage": {"prompt_tokens": 1, "completion_tokens": 1, "total_tokens": 2},
    })


class FakeLLMServer:
    """The server; ``url`` is its root (http://127.0.0.1:PORT). Unscripted paths get Ollama's 404."""

    def __init__(self) -> None:
        self.requests: list[Recorded] = []
        self._script: dict[tuple[str, str], list[Reply]] = {}
        self._lock = threading.Lock()
        self._held: list[threading.Event] = []
        self.late_replies_sent = 0  # held replies written after their release
        self.trickles_completed = 0  # trickled bodies sent to the end (the client kept reading)
        server = self

        class Handler(BaseHTTPRequestHandler):
            protocol_version = "HTTP/1.1"

            def log_message(self, *args: Any) -> None:  # keep test output clean
                pass

            def do_GET(self) -> None:
                server._handle(self)

            def do_POST(self) -> None:
                server._handle(self)

        self._httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self._httpd.daemon_threads = True
        self.port = self._httpd.server_address[1]
        self.url = f"http://127.0.0.1:{self.port}"
        self._thread = threading.Thread(
            target=self._httpd.serve_forever, kwargs={"poll_interval": 0.02}, daemon=True
        )

    def start(self) -> "FakeLLMServer":
        self._thread.start()
        return self

    def close(self) -> None:
        for event in self._held:
            event.set()
        self._httpd.shutdown()
        self._httpd.server_close()

    def script(self, method: str, path: str, *replies: Reply) -> None:
        """Queue replies for ``method path``; the last one repeats once the queue runs down."""
        with self._lock:
            self._script.setdefault((method, path), []).extend(replies)
            self._held.extend(r.hold for r in replies if r.hold is not None)

    def _next(self, method: str, path: str) -> Reply:
        with self._lock:
            queue = self._script.get((method, path))
            if not queue:
                return Reply(status=404, body=b"404 page not found", content_type="text/plain")
            return queue.pop(0) if len(queue) > 1 else queue[0]

    def _handle(self, handler: BaseHTTPRequestHandler) -> None:
        length = int(handler.headers.get("Content-Length") or 0)
        body = handler.rfile.read(length) if length else b""
        with self._lock:
            self.requests.append(Recorded(handler.command, handler.path,
                                          {k.lower(): v for k, v in handler.headers.items()}, body))
        reply = self._next(handler.command, handler.path)
        if reply.hold is not None:
            reply.hold.wait(_HOLD_LIMIT_S)
        try:
            if reply.close_without_reply:
                handler.connection.shutdown(socket.SHUT_RDWR)
                handler.close_connection = True
                return
            handler.send_response(reply.status)
            handler.send_header("Content-Type", reply.content_type)
            handler.send_header("Connection", "close")
            for key, value in reply.headers.items():
                handler.send_header(key, value)
            if reply.chunks is not None:
                handler.send_header("Transfer-Encoding", "chunked")
                handler.end_headers()
                for chunk in reply.chunks:
                    handler.wfile.write(b"%x\r\n%s\r\n" % (len(chunk), chunk))
                    handler.wfile.flush()
                handler.wfile.write(b"0\r\n\r\n")
            else:
                payload = reply.payload()
                handler.send_header("Content-Length", str(len(payload)))
                handler.end_headers()
                if reply.trickle_s > 0:  # every byte well within any read timeout
                    pause = threading.Event()
                    for i in range(len(payload)):
                        handler.wfile.write(payload[i:i + 1])
                        handler.wfile.flush()
                        pause.wait(reply.trickle_s)
                    with self._lock:
                        self.trickles_completed += 1
                else:
                    handler.wfile.write(payload)
            handler.wfile.flush()
            if reply.hold is not None:
                with self._lock:
                    self.late_replies_sent += 1
        except (BrokenPipeError, ConnectionResetError, OSError):
            pass  # the client gave up and hung up: exactly what some tests script
        handler.close_connection = True


def free_port() -> int:
    """A port nothing listens on (bound, then released): connecting to it is refused."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


class silent_port:
    """A listening socket whose accept queue is full, so a new connection is never accepted
    (Linux drops the SYN): the way to get a real connect timeout on 127.0.0.1."""

    def __enter__(self) -> int:
        self._listener = socket.socket()
        self._listener.bind(("127.0.0.1", 0))
        self._listener.listen(0)
        port = self._listener.getsockname()[1]
        self._fillers = []
        for _ in range(3):  # fill the backlog; later connects hang in SYN_SENT
            filler = socket.socket()
            filler.setblocking(False)
            filler.connect_ex(("127.0.0.1", port))
            self._fillers.append(filler)
        return port

    def __exit__(self, *exc: object) -> None:
        for filler in self._fillers:
            filler.close()
        self._listener.close()


@pytest.fixture
def llm_server():
    server = FakeLLMServer().start()
    try:
        yield server
    finally:
        server.close()


def assert_one_line_error(info, *fragments: str) -> str:
    message = str(info.value)
    assert "\n" not in message
    for fragment in fragments:
        assert fragment in message, message
    return message
