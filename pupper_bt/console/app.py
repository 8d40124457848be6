"""The console's web app (FastAPI): one page, a JSON API and a WebSocket for the live view.

Who may do what:

* every request needs the session token when the console listens beyond 127.0.0.1 (``?token=``
  in the URL, or the ``X-Console-Token`` header the page adds); without it, 403;
* the first page to open the WebSocket controls the robot; the others watch (they see everything
  and may press STOP, which is always allowed, but cannot plan, run or replay);
* the controlling page sends a heartbeat every 100 ms; if it closes, or falls silent for
  ``deadman_s``, during a run, the plan is pre-empted (dead-man stop).
"""

from __future__ import annotations

import asyncio
import itertools
import json
import logging
import secrets
from http.cookies import SimpleCookie
from dataclasses import dataclass
from importlib import resources
from typing import Any
from urllib.parse import parse_qs, urlsplit

from fastapi import FastAPI, Request, WebSocket, WebSocketDisconnect
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse
from fastapi.staticfiles import StaticFiles
from starlette.types import ASGIApp, Receive, Scope, Send

from ..errors import PupperError
from .session import ConsoleError, ConsoleSession

__all__ = ["create_app", "ConsoleLimits", "TOKEN_HEADER", "CLIENT_HEADER"]

log = logging.getLogger("pupper_bt")

TOKEN_HEADER = "x-console-token"
CLIENT_HEADER = "x-console-client"
TOKEN_COOKIE = "pupper_console_token"


@dataclass(frozen=True)
class ConsoleLimits:
    """Sizes and rates of the page's traffic (the defaults are what the CLI uses)."""

    max_body_bytes: int = 16 * 1024          # JSON requests: one short command
    max_audio_bytes: int = 4 * 1024 * 1024   # a 30 s WAV at 16 kHz is under 1 MB; webm/opus far less
    max_ws_message_bytes: int = 4096
    frame_hz: float = 20.0
    deadman_s: float = 0.4                   # + one frame period < the 0.5 s the page promises


def _error(status: int, message: str) -> JSONResponse:
    return JSONResponse({"error": message}, status_code=status)


class _Guard:
    """ASGI middleware: the token on every request and WebSocket, and the body size limits,
    before any route runs (so an oversized upload is refused before it is read)."""

    def __init__(self, app: ASGIApp, *, token: str | None, limits: ConsoleLimits) -> None:
        self.app = app
        self.token = token
        self.limits = limits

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
        WebSockets, which browsers let cross origins): the page's Origin must be this console.
        Without a token, the Host must be a loopback name too (a DNS-rebinding site uses its own)."""
        headers = {k.decode("latin-1"): v.decode("latin-1") for k, v in scope.get("headers", [])}
        host = headers.get("host", "")
        origin = headers.get("origin")
        if origin is not None and origin != "null" and urlsplit(origin).netloc != host:
            return f"requests from {origin} are not allowed: open the console's own page"
        if self.token is None:
            name = urlsplit(f"//{host}").hostname or ""
            if name not in ("127.0.0.1", "localhost", "::1"):
                return f"this console answers only to 127.0.0.1, not to {host!r}: open http://127.0.0.1:PORT/"
        return None

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] not in ("http", "websocket"):
            return await self.app(scope, receive, send)
        foreign = self._foreign(scope)
        if foreign is not None:
            if scope["type"] == "websocket":
                await send({"type": "websocket.close", "code": 4403})
                return
            return await _error(403, foreign)(scope, receive, send)
        if not self._token_ok(scope):
            if scope["type"] == "websocket":
                await send({"type": "websocket.close", "code": 4403})
                return
            response = _error(403, "this console needs its token: open the URL it printed at start "
                                   "(ending in ?token=...)")
            return await response(scope, receive, send)
        if scope["type"] == "http" and scope["method"] in ("POST", "PUT", "PATCH"):
            limit = (self.limits.max_audio_bytes if scope["path"] == "/api/audio"
                     else self.limits.max_body_bytes)
            length = dict(scope.get("headers", [])).get(b"content-length")
            if length is None:
                return await _error(411, "send a Content-Length header (no chunked uploads)")(
                    scope, receive, send)
            try:
                size = int(length)
            except ValueError:
                size = limit + 1
            if size > limit:
                what = "audio clip" if scope["path"] == "/api/audio" else "request"
                return await _error(413, f"{what} of {size} bytes is over the limit of {limit} "
                                         f"bytes: {'record a shorter command' if what == 'audio clip' else 'send one short command'}")(
                    scope, receive, send)
        if self.token is not None and scope["type"] == "http":
            # The page's own assets and its WebSocket carry the token as a cookie from now on.
            cookie = f"{TOKEN_COOKIE}={self.token}; Path=/; HttpOnly; SameSite=Strict".encode()

            async def send_with_cookie(message) -> None:
                if message["type"] == "http.response.start":
                    message = {**message, "headers": [*message.get("headers", []),
                                                      (b"set-cookie", cookie)]}
                await send(message)

            return await self.app(scope, receive, send_with_cookie)
        await self.app(scope, receive, send)


@dataclass
class _Client:
    id: str
    ws: WebSocket
    last_seen_s: float


class _Room:
    """The connected pages: which one controls, when each was last heard from."""

    def __init__(self) -> None:
        self.clients: dict[str, _Client] = {}
        self.controller: str | None = None
        self._ids = itertools.count(1)

    def join(self, ws: WebSocket, now_s: float) -> _Client:
        client = _Client(f"c{next(self._ids)}-{secrets.token_hex(4)}", ws, now_s)
        self.clients[client.id] = client
        if self.controller is None:
            self.controller = client.id
        return client

    def leave(self, client: _Client) -> bool:
        """Forget ``client``; True if it was the controller."""
        self.clients.pop(client.id, None)
        if self.controller == client.id:
            self.controller = None
            return True
        return False


async def _read_json(request: Request) -> dict:
    body = await request.body()
    try:
        data = json.loads(body or b"{}")
    except ValueError:
        raise ConsoleError("the request body is not JSON: send {\"text\": \"...\"}", status_code=400) from None
    if not isinstance(data, dict):
        raise ConsoleError("the request body must be a JSON object", status_code=400)
    return data


def _int_field(data: dict, name: str) -> int:
    value = data.get(name)
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConsoleError(f"{name} must be an integer", status_code=400)
    return value


def create_app(
    session: ConsoleSession,
    *,
    token: str | None = None,
    limits: ConsoleLimits = ConsoleLimits(),
    info: dict | None = None,
) -> Any:
    """The ASGI app for ``session``. ``token``: required on every request when not None.
    ``info``: shown on the page (backend, parser, ...)."""
    static = resources.files("pupper_bt.console") / "static"
    room = _Room()
    clock = session.clock
    latest: dict[str, Any] = {"frame": None}
    info = dict(info or {})
    info["voice"] = session.pipeline.transcriber is not None

    def frame(seq: int) -> dict:
        try:
            pose = session.robot.backend.pose()
        except Exception:  # the live view must never take the console down
            log.exception("console: reading the pose failed")
            pose = None
        if pose is not None:
            pose = {k: pose.get(k) for k in ("x_m", "y_m", "theta_rad", "state", "time_s")}
        return {"type": "frame", "seq": seq, "t": clock.now(), "pose": pose,
                "run": session.snapshot(), "running": session.running,
                "controller": room.controller is not None, "pages": len(room.clients)}

    async def ticker() -> None:
        """One loop for frames and the dead-man check, at ``frame_hz`` on absolute deadlines
        (the event loop's own monotonic clock), so the rate does not drift with the work done."""
        period = 1.0 / limits.frame_hz
        loop = asyncio.get_running_loop()
        next_s = loop.time()
        for seq in itertools.count():
            try:
                latest["frame"] = frame(seq)
                woken, latest["event"] = latest["event"], asyncio.Event()
                woken.set()
                if session.running:
                    controller = room.clients.get(room.controller or "")
                    if controller is None:
                        session.request_stop("dead-man stop: no page controls the robot")
                    elif clock.now() - controller.last_seen_s > limits.deadman_s:
                        session.request_stop("dead-man stop: the controlling page stopped answering")
            except Exception:  # this loop is the dead-man watchdog: it must outlive any bug
                log.exception("console: live-view tick failed")
            next_s += period
            await asyncio.sleep(max(0.0, next_s - loop.time()))

    async def lifespan(app):
        session.open()
        latest["event"] = asyncio.Event()
        task = asyncio.create_task(ticker())
        try:
            yield
        finally:
            task.cancel()
            await asyncio.to_thread(session.close)

    app = FastAPI(title="pupper_bt console", lifespan=lifespan, docs_url=None, redoc_url=None,
                  openapi_url=None)
    app.mount("/static", StaticFiles(directory=str(static)), name="static")

    @app.exception_handler(ConsoleError)
    async def console_error(request: Request, exc: ConsoleError):
        return _error(exc.status_code, str(exc))

    @app.exception_handler(PupperError)
    async def pupper_error(request: Request, exc: PupperError):
        return _error(400, str(exc))

    def require_controller(request: Request) -> None:
        client = request.headers.get(CLIENT_HEADER)
        if room.controller is None:
            raise ConsoleError("no page controls the robot: open the console page (the first page "
                               "open takes control), or press Take control", status_code=409)
        if client != room.controller:
            raise ConsoleError("another page controls the robot: this one can only watch "
                               "(close the other page, then press Take control)", status_code=409)

    @app.get("/", response_class=HTMLResponse)
    async def index():
        return FileResponse(str(static / "index.html"), headers={"Cache-Control": "no-store"})

    @app.get("/api/state")
    async def state():
        return {"info": info, "running": session.running, "controller": room.controller is not None}

    @app.post("/api/plan")
    async def plan(request: Request):
        require_controller(request)
        data = await _read_json(request)
        text = data.get("text")
        if not isinstance(text, str):
            raise ConsoleError("text must be a string: type a command such as \"turn left and sit\"",
                               status_code=400)
        view = await asyncio.to_thread(session.plan_text, text)
        return _with_auto_run(view, bool(data.get("auto_run")))

    @app.post("/api/audio")
    async def audio(request: Request):
        require_controller(request)
        kind = request.headers.get("content-type", "").split(";")[0].strip().lower()
        if not (kind.startswith("audio/") or kind == "video/webm"):
            raise ConsoleError(f"upload audio (audio/webm, audio/ogg, audio/wav), not {kind or 'nothing'}",
                               status_code=415)
        data = await request.body()
        if not data:
            raise ConsoleError("the audio clip is empty: hold the button while you speak", status_code=400)
        suffix = {"audio/wav": ".wav", "audio/x-wav": ".wav", "audio/ogg": ".ogg"}.get(kind, ".webm")
        view = await asyncio.to_thread(session.plan_audio, data, suffix=suffix)
        return _with_auto_run(view, request.query_params.get("auto_run") == "1")

    def _with_auto_run(view, auto_run: bool) -> dict:
        result = {"plan": view.to_dict(), "run": None}
        if auto_run and view.runnable and not view.needs_confirmation:
            try:
                result["run"] = session.run(view.turn_id, confirmed=False)
            except ConsoleError as exc:
                result["run_error"] = str(exc)
        return result

    @app.post("/api/run")
    async def run(request: Request):
        require_controller(request)
        data = await _read_json(request)
        return session.run(_int_field(data, "turn_id"), confirmed=True)

    @app.post("/api/stop")
    async def stop():
        return {"was_running": session.request_stop("STOP pressed")}

    @app.get("/api/history")
    async def history():
        return {"history": await asyncio.to_thread(session.history)}

    @app.post("/api/replay")
    async def replay(request: Request):
        require_controller(request)
        data = await _read_json(request)
        view = await asyncio.to_thread(session.replay, _int_field(data, "index"))
        return {"plan": view.to_dict(), "run": None}

    @app.websocket("/ws")
    async def websocket(ws: WebSocket):
        await ws.accept()
        client = room.join(ws, clock.now())
        await ws.send_json({"type": "hello", "client": client.id,
                            "controller": room.controller == client.id, "info": info})

        async def sender() -> None:
            while True:
                await latest["event"].wait()   # woken by the ticker for every new frame
                await ws.send_json({**latest["frame"], "you_control": room.controller == client.id})

        sending = asyncio.create_task(sender())
        try:
            while True:
                message = await ws.receive_text()
                client.last_seen_s = clock.now()
                if len(message) > limits.max_ws_message_bytes:
                    continue
                try:
                    kind = json.loads(message).get("type")
                except (ValueError, AttributeError):
                    continue
                if kind == "stop":
                    session.request_stop("STOP pressed")
                elif kind == "take" and room.controller is None:
                    room.controller = client.id
        except WebSocketDisconnect:
            pass
        except (KeyError, RuntimeError):  # a binary frame, or a socket torn down under us
            log.info("console: page %s sent something unusable, dropping it", client.id)
        finally:
            sending.cancel()
            if room.leave(client) and session.running:
                session.request_stop("dead-man stop: the controlling page disconnected")

    return _Guard(app, token=token, limits=limits)
