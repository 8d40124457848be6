"""Who may reach the console, and how much they may send: the ASGI layer in front of the app.

Checked for every HTTP request and WebSocket before any route runs, in this order:

* origin: when a browser says where the request comes from (``Origin``), it must be this console's
  own page, same scheme, host and port. ``null`` (a sandboxed iframe, a downloaded ``file://``
  page) and ``https://`` for an ``http://`` console are foreign like any other web site;
* host: without a token, a loopback name only (a DNS-rebinding site sends its own);
* token: when one is required, in the same-site cookie the first page load sets (or ``?token=``,
  or the ``X-Console-Token`` header); the cookie lets the page drop it from its address bar;
* connections: WebSockets open plus requests in flight, per client address and in total, and a
  request rate per client address, so 50 watcher sockets or a flood of requests cannot starve the
  controlling page. A request over the rate waits its turn; one over a cap is answered only after
  ``refusal_delay_s``, so a client that floods waits instead of spinning (on the console's
  machine too, where the controlling page's browser may be). STOP, and the requests of the page
  in control (its client id, which only it was told), are never capped or slowed;
* body: read here, whatever its framing (``Content-Length``, chunked; both together is refused),
  up to the limit and within a deadline, before the route sees any of it.

:class:`RedactTokens` keeps the token out of uvicorn's access and error logs.
"""

from __future__ import annotations

import asyncio
import logging
import re
import secrets
from collections import Counter
from dataclasses import dataclass
from http.cookies import SimpleCookie
from typing import Callable
from urllib.parse import parse_qs, urlsplit

from starlette.responses import JSONResponse
from starlette.types import ASGIApp, Message, Receive, Scope, Send

__all__ = ["Access", "ConsoleLimits", "RedactTokens", "TOKEN_HEADER", "TOKEN_COOKIE", "CLIENT_HEADER"]

log = logging.getLogger("pupper_bt")

TOKEN_HEADER = "x-console-token"
CLIENT_HEADER = "x-console-client"
TOKEN_COOKIE = "pupper_console_token"
#: The page's scheme for each scope scheme: a WebSocket's Origin is its page's, http(s).
_PAGE_SCHEME = {"http": "http", "ws": "http", "https": "https", "wss": "https"}
#: Close code for a WebSocket refused because too many are open ("try again later").
TRY_AGAIN_LATER = 1013


@dataclass(frozen=True)
class ConsoleLimits:
    """Sizes, rates and connection caps of the page's traffic (the defaults are what the CLI uses)."""

    max_body_bytes: int = 16 * 1024          # JSON requests: one short command
    max_audio_bytes: int = 4 * 1024 * 1024   # a 30 s WAV at 16 kHz is under 1 MB; webm/opus far less
    body_timeout_s: float = 30.0             # a body trickled in slower than this is dropped
    max_ws_message_bytes: int = 4096
    frame_hz: float = 20.0
    deadman_s: float = 0.4                   # + one frame period < the 0.5 s the page promises
    max_connections_per_client: int = 8      # a few tabs of one person: each page holds 1-3
    max_connections: int = 32                # a class watching one robot
    requests_per_s_per_client: float = 20.0  # a page makes a few per command
    request_burst: int = 40                  # a page's load (its assets, history, socket) and more
    refusal_delay_s: float = 1.0             # how long a refused client waits for its answer


def _error(status: int, message: str, *, close: bool = False) -> JSONResponse:
    headers = {"connection": "close"} if close else None
    return JSONResponse({"error": message}, status_code=status, headers=headers)


class _Disconnected(Exception):
    """The client went away while its body was being read."""


class RedactTokens(logging.Filter):
    """Rewrites ``token=...`` in a record's message and arguments (uvicorn logs request paths,
    query string included, at ``-v``). Attach it to the ``uvicorn.access`` and ``uvicorn.error``
    loggers."""

    _PATTERN = re.compile(r"(token=)[^&\s\"']+", re.IGNORECASE)

    def filter(self, record: logging.LogRecord) -> bool:
        if isinstance(record.msg, str):
            record.msg = self._PATTERN.sub(r"\1<redacted>", record.msg)
        if isinstance(record.args, tuple):
            record.args = tuple(self._PATTERN.sub(r"\1<redacted>", a) if isinstance(a, str) else a
                                for a in record.args)
        return True


class Access:
    """ASGI middleware: origin, host, token, connection caps and body limits (see the module)."""

    def __init__(self, app: ASGIApp, *, token: str | None, limits: ConsoleLimits,
                 in_control: Callable[[str], bool] = lambda client_id: False) -> None:
        self.app = app
        self.token = token
        self.limits = limits
        self.in_control = in_control   # is this X-Console-Client the page in control?
        self._open: Counter[str] = Counter()
        self._buckets: dict[str, tuple[float, float]] = {}   # client -> (tokens, when)
        self._held = 0                                        # refusals being delayed now
        self._refusing: set[str] = set()                      # logged once per episode

    # -- who -----------------------------------------------------------------------------------
    def _token_ok(self, scope: Scope) -> bool:
        if self.token is None:
            return True
        query = parse_qs(scope.get("query_string", b"").decode("latin-1"))
        given = [(query.get("token") or [""])[0]]
        for key, value in scope.get("headers", []):
            if key == TOKEN_HEADER.encode():
                given.append(value.decode("latin-1"))
            elif key == b"cookie":
                cookie = SimpleCookie()
                try:
                    cookie.load(value.decode("latin-1"))
                except Exception:  # a malformed cookie is no token, not a crash
                    continue
                if TOKEN_COOKIE in cookie:
                    given.append(cookie[TOKEN_COOKIE].value)
        expected = self.token.encode()
        return any(secrets.compare_digest(g.encode(), expected) for g in given if g)

    def _foreign(self, scope: Scope) -> str | None:
        """Why this request comes from somewhere it should not, or None.

        Another web site open in the same browser may send requests to 127.0.0.1 (and open
        WebSockets, which browsers let cross origins): the page's Origin must be this console,
        scheme included. A request with no Origin is not from a web page (curl, a script), and
        still needs the token or a loopback Host."""
        headers = {k.decode("latin-1"): v.decode("latin-1") for k, v in scope.get("headers", [])}
        host = headers.get("host", "").lower()
        origin = headers.get("origin")
        if origin is not None:
            expected = f"{_PAGE_SCHEME.get(scope.get('scheme', 'http'), 'http')}://{host}"
            parts = urlsplit(origin.strip().lower())
            if origin.strip().lower() == "null" or f"{parts.scheme}://{parts.netloc}" != expected:
                return f"requests from {origin} are not allowed: open the console's own page"
        if self.token is None:
            name = urlsplit(f"//{host}").hostname or ""
            if name not in ("127.0.0.1", "localhost", "::1"):
                return f"this console answers only to 127.0.0.1, not to {host!r}: open http://127.0.0.1:PORT/"
        return None

    # -- how much ------------------------------------------------------------------------------
    def _over_cap(self, client: str) -> str | None:
        if self._open[client] >= self.limits.max_connections_per_client:
            return (f"too many connections from {client} ({self._open[client]}): "
                    "close some of this console's pages, then reload")
        if sum(self._open.values()) >= self.limits.max_connections:
            return (f"the console has {self.limits.max_connections} connections open, its limit: "
                    "close some of its pages, then reload")
        return None

    async def _pace(self, client: str) -> str | None:
        """Wait for ``client``'s turn under its request rate (a token bucket); a refusal if its
        turn is further off than ``refusal_delay_s`` (after waiting that long)."""
        loop = asyncio.get_running_loop()
        now_s = loop.time()
        rate, burst = self.limits.requests_per_s_per_client, float(self.limits.request_burst)
        tokens, then_s = self._buckets.get(client, (burst, now_s))
        tokens = min(burst, tokens + (now_s - then_s) * rate)
        wait_s = max(0.0, (1.0 - tokens) / rate)
        if wait_s > self.limits.refusal_delay_s:
            self._buckets[client] = (tokens, now_s)
            await asyncio.sleep(self.limits.refusal_delay_s)
            return (f"too many requests from {client} (over {rate:g} a second): "
                    "wait a moment, then reload")
        self._buckets[client] = (tokens - 1.0, now_s)   # queued: the next one waits longer
        if len(self._buckets) > 4096:                   # forget clients that went quiet
            self._buckets = {k: v for k, v in self._buckets.items() if now_s - v[1] < 60.0}
        if wait_s > 0:
            await asyncio.sleep(wait_s)
        return None

    async def _refuse(self, client: str, message: str, scope: Scope, receive: Receive,
                      send: Send, *, status: int, delay: bool) -> None:
        """Answer a refused client, after ``refusal_delay_s`` unless too many wait already."""
        if client not in self._refusing:
            self._refusing.add(client)
            log.warning("console: %s", message)
        if delay and self._held < 2 * self.limits.max_connections:
            self._held += 1
            try:
                await asyncio.sleep(self.limits.refusal_delay_s)
            finally:
                self._held -= 1
        if scope["type"] == "websocket":   # accepted, then closed with a reason the page can show
            await receive()
            await send({"type": "websocket.accept"})
            return await send({"type": "websocket.close", "code": TRY_AGAIN_LATER,
                               "reason": message[:120]})
        return await _error(status, message, close=True)(scope, receive, send)

    async def _read_body(self, receive: Receive, limit: int) -> bytes | None:
        """The whole body, or None once it is over ``limit`` bytes (the rest is never read)."""
        chunks, size = [], 0
        while True:
            message = await receive()
            if message["type"] == "http.disconnect":
                raise _Disconnected
            chunk = message.get("body", b"")
            size += len(chunk)
            if size > limit:
                return None
            chunks.append(chunk)
            if not message.get("more_body", False):
                return b"".join(chunks)

    async def _limited(self, scope: Scope, receive: Receive, send: Send) -> None:
        """Read a POST's body under the limits, then hand it to the app in one message."""
        audio = scope["path"] == "/api/audio"
        limit = self.limits.max_audio_bytes if audio else self.limits.max_body_bytes
        what, hint = (("audio clip", "record a shorter command") if audio
                      else ("request", "send one short command"))
        headers = dict(scope.get("headers", []))
        length = headers.get(b"content-length")
        if length is not None and b"transfer-encoding" in headers:
            log.warning("console: refused a request with both Content-Length and Transfer-Encoding")
            return await _error(400, "send Content-Length or chunked, not both", close=True)(
                scope, receive, send)
        try:
            declared = int(length) if length is not None else 0
        except ValueError:
            log.info("console: refused a Content-Length of %r", length[:40])
            return await _error(400, "Content-Length must be a number of bytes", close=True)(
                scope, receive, send)
        over = _error(413, f"{what} is over the limit of {limit} bytes: {hint}", close=True)
        if declared > limit:
            return await over(scope, receive, send)
        try:
            body = await asyncio.wait_for(self._read_body(receive, limit), self.limits.body_timeout_s)
        except _Disconnected:
            return None
        except asyncio.TimeoutError:
            log.info("console: a %s took over %g s to arrive", what, self.limits.body_timeout_s)
            return await _error(408, f"the {what} took over {self.limits.body_timeout_s:g} s to "
                                     "arrive: send it again", close=True)(scope, receive, send)
        if body is None:
            log.info("console: refused a %s over %d bytes", what, limit)
            return await over(scope, receive, send)
        delivered = False

        async def replay() -> Message:
            nonlocal delivered
            if not delivered:
                delivered = True
                return {"type": "http.request", "body": body, "more_body": False}
            return await receive()   # after the body: only the disconnect is left

        await self.app(scope, replay, send)

    # -- the gate ------------------------------------------------------------------------------
    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] not in ("http", "websocket"):
            return await self.app(scope, receive, send)
        websocket = scope["type"] == "websocket"
        refusal = self._foreign(scope)
        if refusal is None and not self._token_ok(scope):
            refusal = ("this console needs its token: open the URL it printed at start "
                       "(ending in ?token=...)")
        if refusal is not None:
            if websocket:
                return await send({"type": "websocket.close", "code": 4403})
            return await _error(403, refusal)(scope, receive, send)
        client = (scope.get("client") or ("unknown",))[0]
        capped = not (scope["type"] == "http" and (scope["path"] == "/api/stop" or self.in_control(
            dict(scope.get("headers", [])).get(CLIENT_HEADER.encode(), b"").decode("latin-1"))))
        if capped:
            over = self._over_cap(client)
            if over is not None:
                return await self._refuse(client, over, scope, receive, send, status=503, delay=True)
            self._open[client] += 1
        try:
            if capped:
                too_fast = await self._pace(client)
                if too_fast is not None:
                    return await self._refuse(client, too_fast, scope, receive, send, status=429,
                                              delay=False)   # it has waited already
                self._refusing.discard(client)
            if not websocket and self.token is not None:
                send = self._with_cookie(send)
            if not websocket and scope["method"] in ("POST", "PUT", "PATCH"):
                return await self._limited(scope, receive, send)
            await self.app(scope, receive, send)
        finally:
            if capped:
                self._open[client] -= 1
                if self._open[client] <= 0:
                    del self._open[client]

    def _with_cookie(self, send: Send) -> Send:
        """The page's own assets and its WebSocket carry the token as a cookie from now on."""
        cookie = f"{TOKEN_COOKIE}={self.token}; Path=/; HttpOnly; SameSite=Strict".encode()

        async def send_with_cookie(message: Message) -> None:
            if message["type"] == "http.response.start":
                message = {**message, "headers": [*message.get("headers", []),
                                                  (b"set-cookie", cookie),
                                                  (b"referrer-policy", b"same-origin")]}
            await send(message)

        return send_with_cookie
