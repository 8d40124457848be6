"""The one place language-model parsers talk HTTP: bounded in time and size, errors made readable.

Every request has a connect timeout and a read timeout, *and* one total deadline on the whole
exchange (``deadline_s``, default ``$PUPPER_LLM_TIMEOUT`` or 30 s). requests' read timeout bounds
each socket read only, and urllib3 keeps reading until a whole chunk has arrived, so a server
trickling one byte a second held a call for minutes. With a real clock the exchange therefore runs
in a worker thread and the caller waits on the clock for at most the deadline: at the deadline the
caller gets a ParserError, the worker's socket is shut down, and whatever the worker still receives
is thrown away (a reply after the deadline is never used). ``on_waiting`` is told once, after
``progress_after_s``, that the answer is taking a while (the CLI prints it). The body is streamed
and reading stops past ``max_response_bytes``. Each call uses
its own connection, closed afterwards, so a reply that arrives after the caller gave up lands on a
dead socket and can never be mistaken for the answer to a later request.

Every transport failure becomes a one-line :class:`ParserError` naming the URL and what to do;
what an HTTP status *means* is left to the parser, which knows its API.
"""

from __future__ import annotations

import json
import logging
import os
import socket
import threading
from dataclasses import dataclass, field
from typing import Any, Callable
from urllib.parse import urlsplit

from ..clock import Clock, FakeClock, MonotonicClock
from ..errors import ParserError
from ..hints import flag_hint
from ..jsonfile import JsonTooDeep, loads_bounded

__all__ = ["HttpReply", "HttpJsonClient", "one_line", "error_text", "check_http_url",
           "default_deadline_s", "DEFAULT_DEADLINE_S", "DEADLINE_ENV"]

log = logging.getLogger("pupper_bt")

_CHUNK_BYTES = 8192
_SHOWN_CHARS = 160

DEFAULT_DEADLINE_S = 30.0
DEADLINE_ENV = "PUPPER_LLM_TIMEOUT"


def default_deadline_s() -> float:
    """``$PUPPER_LLM_TIMEOUT`` seconds if it is a positive number, else 30 s."""
    value = os.environ.get(DEADLINE_ENV, "").strip()
    if value:
        try:
            seconds = float(value)
        except ValueError:
            seconds = float("nan")
        if 0 < seconds <= 600:
            return seconds
        log.warning("%s=%r is not a number of seconds in (0, 600]: using %g s",
                    DEADLINE_ENV, value, DEFAULT_DEADLINE_S)
    return DEFAULT_DEADLINE_S


def one_line(text: object, limit: int = _SHOWN_CHARS) -> str:
    """``text`` squeezed onto one short line, for quoting a server inside an error message."""
    flat = " ".join(str(text).split())
    return flat if len(flat) <= limit else flat[: limit - 3] + "..."


def check_http_url(url: str, *, setting: str, example: str) -> str:
    """``url`` without a trailing slash, or ParserError if it is not an http(s) URL with a host."""
    try:
        parts = urlsplit(url.strip())
        host = parts.hostname
        _ = parts.port  # raises ValueError for a port that is not a number
        scheme = parts.scheme
    except ValueError:  # also an unclosed IPv6 bracket, "http://[::1"
        host, scheme = None, ""
    if scheme not in ("http", "https") or not host:
        raise ParserError(f"{url!r} is not an http(s) URL: set {setting} like {example}")
    return url.strip().rstrip("/")


def error_text(payload: Any) -> str | None:
    """The error message inside a server's JSON error body, in the shapes servers use.

    Ollama: ``{"error": "..."}``; OpenAI: ``{"error": {"message": ...}}``; FastAPI servers
    (llama-cpp-python): ``{"detail": ...}``.
    """
    if not isinstance(payload, dict):
        return None
    for key in ("error", "detail", "message"):
        value = payload.get(key)
        if isinstance(value, dict):
            value = value.get("message") or json.dumps(value)
        elif isinstance(value, list) and value:
            first = value[0]
            value = first.get("msg", json.dumps(first)) if isinstance(first, dict) else first
        if value:
            return one_line(value)
    return None


@dataclass(frozen=True)
class HttpReply:
    """What a server sent back, read up to the size cap."""

    url: str
    status: int
    body: bytes
    truncated: bool  # the server sent more than the cap; ``body`` is the first part only

    def text(self) -> str:
        return self.body.decode("utf-8", errors="replace")

    def json_objects(self) -> list[Any] | None:
        """The body as JSON: ``[document]``, or one object per line for newline-delimited JSON
        (a server that streams despite ``stream: false``); None when it is neither."""
        text = self.text().strip()
        if not text:
            return None
        try:
            return [loads_bounded(text)]
        except JsonTooDeep:
            return None  # not an answer any server gives: the parser reports it as unreadable
        except ValueError:
            pass
        objects = []
        for line in text.splitlines():
            line = line.strip()
            if not line:
                continue
            try:
                objects.append(loads_bounded(line))
            except ValueError:  # JsonTooDeep included
                return None
        return objects or None


@dataclass(frozen=True)
class HttpJsonClient:
    """JSON over HTTP for one kind of server, with the hints its error messages give.

    ``service`` names the server in messages ("Ollama"); ``setting`` says where its URL is set
    ("OLLAMA_URL", plus the flag when the program has one); ``start_hint`` says how to get one running.

    ``deadline_s`` bounds the whole request, connect included; ``read_timeout_s`` bounds each
    silence on the socket and, for compatibility, the total as well (the smaller one applies).
    ``on_waiting(message)`` is called once, from the calling thread, when ``progress_after_s``
    has passed without an answer.
    """

    service: str
    setting: str
    start_hint: str
    connect_timeout_s: float = 2.0
    read_timeout_s: float = 60.0
    max_response_bytes: int = 64 * 1024
    clock: Clock = field(default_factory=MonotonicClock)
    deadline_s: float = field(default_factory=default_deadline_s)
    progress_after_s: float = 2.0
    on_waiting: Callable[[str], None] | None = None

    @property
    def total_s(self) -> float:
        """The total deadline that applies to one request."""
        return min(self.deadline_s, self.read_timeout_s)

    def get(self, url: str, *, headers: dict[str, str] | None = None) -> HttpReply:
        return self._request("GET", url, None, headers)

    def post(self, url: str, body: dict, *, headers: dict[str, str] | None = None) -> HttpReply:
        return self._request("POST", url, body, headers)

    def fail(self, url: str, problem: str, action: str) -> ParserError:
        """The one-line error: who, where, what happened, what to do."""
        return ParserError(f"{self.service} at {url}: {problem}; {action}")

    def _request(
        self, method: str, url: str, body: dict | None, headers: dict[str, str] | None
    ) -> HttpReply:
        started = self.clock.now()
        deadline = started + self.total_s
        wait = self.clock.wait
        if isinstance(self.clock, FakeClock):
            # Simulated time cannot wait for a thread: run inline, checking between chunks.
            return self._exchange(method, url, body, headers, started, deadline, _Call())
        call = _Call()
        worker = threading.Thread(
            target=call.run, args=(self._exchange, method, url, body, headers, started, deadline, call),
            name="pupper_bt-http", daemon=True)
        worker.start()
        answered = False
        try:
            first = min(self.progress_after_s, self.total_s)
            answered = wait(call.done, first)
            if not answered and first < self.total_s:
                message = (f"still waiting for {self.service} at {url} after {first:g} s "
                           f"(gives up at {self.total_s:g} s"
                           f"{flag_hint('--llm-timeout', '; --llm-timeout changes that')})")
                log.info("%s", message)
                if self.on_waiting is not None:
                    self.on_waiting(message)
                answered = wait(call.done, max(0.0, deadline - self.clock.now()))
        finally:
            if not answered:  # the deadline, or Ctrl+C while waiting
                call.abandon()
        if not answered:
            raise self._timed_out(url)
        if call.error is not None:
            raise call.error
        return call.reply

    def _exchange(
        self, method: str, url: str, body: dict | None, headers: dict[str, str] | None,
        started: float, deadline: float, call: "_Call",
    ) -> HttpReply:
        import requests  # lazily: the CLI with the rule parser never pays for it

        sent_headers = {"Accept": "application/json", "Connection": "close", **(headers or {})}
        session = requests.Session()
        # Proxies from the environment would route 127.0.0.1 or a lab server elsewhere.
        session.trust_env = False
        try:
            try:
                response = session.request(
                    method,
                    url,
                    json=body,
                    headers=sent_headers,
                    timeout=(min(self.connect_timeout_s, self.total_s),
                             min(self.read_timeout_s, self.total_s)),
                    stream=True,
                    allow_redirects=False,
                )
            except requests.exceptions.RequestException as exc:
                raise self._translate(url, exc) from exc
            call.response = response
            with response:
                if 300 <= response.status_code < 400:
                    where = one_line(response.headers.get("Location", "elsewhere"))
                    raise self.fail(
                        url,
                        f"redirected (HTTP {response.status_code}) to {where}",
                        f"set {self.setting} to the final URL",
                    )
                declared = response.headers.get("Content-Length", "")
                if response.status_code < 400 and declared.isdigit() and (
                    int(declared) > self.max_response_bytes
                ):
                    raise self._too_large(url, int(declared))
                chunks: list[bytes] = []
                size = 0
                truncated = False
                try:
                    for chunk in response.iter_content(_CHUNK_BYTES):
                        if call.abandoned:
                            raise self._timed_out(url)
                        chunks.append(chunk)
                        size += len(chunk)
                        if size > self.max_response_bytes:
                            truncated = True
                            break
                        if self.clock.now() > deadline:
                            raise self._timed_out(url)
                except requests.exceptions.RequestException as exc:
                    raise self._translate(url, exc) from exc
                if self.clock.now() > deadline:
                    # Complete, but after the caller's deadline: a late answer is not used.
                    raise self._timed_out(url)
                reply = HttpReply(url, response.status_code, b"".join(chunks), truncated)
        finally:
            session.close()
        log.debug(
            "%s %s -> HTTP %d, %d bytes in %.3f s",
            method, url, reply.status, len(reply.body), self.clock.now() - started,
        )
        if reply.truncated and reply.status < 400:
            raise self._too_large(url, None)
        return reply

    def _too_large(self, url: str, size: int | None) -> ParserError:
        told = f"{size} bytes" if size is not None else "more than that"
        return self.fail(
            url,
            f"answer too large ({told}; the limit is {self.max_response_bytes} bytes)",
            f"an answer is a few command names: check that {self.setting} points at the "
            "language model server and that the model is not rambling",
        )

    def _timed_out(self, url: str) -> ParserError:
        return self.fail(
            url,
            f"no complete answer within {self.total_s:g} s (gave up; "
            "a late answer is ignored)",
            "the model may still be loading or be too slow for this machine: retry, "
            "or use a smaller model",
        )

    def _translate(self, url: str, exc: Exception) -> ParserError:
        import requests
        from urllib3.exceptions import ReadTimeoutError

        if isinstance(exc, requests.exceptions.ConnectTimeout):
            return self.fail(
                url,
                f"no connection within {self.connect_timeout_s:g} s",
                f"check the host and port in {self.setting}, {self.start_hint}"
                f"{_offline_hint()}",
            )
        if isinstance(exc, requests.exceptions.ReadTimeout) or (
            exc.args and isinstance(exc.args[0], ReadTimeoutError)
        ):
            return self._timed_out(url)
        if isinstance(exc, (requests.exceptions.InvalidURL, requests.exceptions.MissingSchema,
                            requests.exceptions.InvalidSchema)):
            return ParserError(f"{url!r} is not a usable URL ({one_line(exc)}): fix {self.setting}")
        if isinstance(exc, requests.exceptions.SSLError):
            return self.fail(url, "TLS handshake failed", f"check https vs http in {self.setting}")
        if isinstance(exc, (requests.exceptions.ChunkedEncodingError,
                            requests.exceptions.ContentDecodingError)):
            return self.fail(
                url, "the answer was cut off or garbled", "retry; if it persists, check the server"
            )
        if isinstance(exc, requests.exceptions.ConnectionError):
            detail = str(exc)
            if "refused" in detail.lower():
                problem = "connection refused (nothing is listening there)"
            elif "resolve" in detail.lower() or "name or service" in detail.lower():
                problem = "host name not found"
            elif "reset" in detail.lower() or "aborted" in detail.lower() or (
                "closed" in detail.lower()
            ):
                problem = "the server closed the connection without answering"
            else:
                problem = f"cannot connect ({one_line(detail, 100)})"
            return self.fail(
                url, problem, f"{self.start_hint}, set {self.setting}{_offline_hint()}"
            )
        return self.fail(url, f"request failed ({type(exc).__name__})", f"retry{_offline_hint()}")


def _offline_hint() -> str:
    return flag_hint("--parser", ", or use --parser rules")


class _Call:
    """One exchange running in a worker thread: its result, and how the caller abandons it."""

    def __init__(self) -> None:
        self.done = threading.Event()
        self.reply: HttpReply | None = None
        self.error: BaseException | None = None
        self.response: Any = None
        self.abandoned = False

    def run(self, exchange: Callable[..., HttpReply], *args: Any) -> None:
        try:
            self.reply = exchange(*args)
        except BaseException as exc:  # handed to the caller, who re-raises it
            self.error = exc
        finally:
            self.done.set()

    def abandon(self) -> None:
        """The caller gave up: shut the socket so the worker stops reading, never use its result."""
        self.abandoned = True
        raw = getattr(self.response, "raw", None)
        for sock in (getattr(getattr(raw, "_connection", None), "sock", None),
                     getattr(getattr(getattr(getattr(raw, "_fp", None), "fp", None), "raw", None),
                             "_sock", None)):
            if isinstance(sock, socket.socket):
                try:
                    sock.shutdown(socket.SHUT_RDWR)
                except OSError:
                    pass
                return
