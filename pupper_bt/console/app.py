"""The console's web app (FastAPI): one page, a JSON API and a WebSocket for the live view.

Who may do what (who may connect at all, and how much they may send, is :mod:`.access`):

* nobody controls the robot until a page asks (Take control); the others watch (they see
  everything and may press STOP, which is always allowed, but cannot plan, run or replay). When
  the controlling page leaves or releases control, nobody has it until another page asks;
* the controlling page sends a heartbeat every 100 ms; if it closes, or falls silent for
  ``deadman_s``, during a run, the plan is pre-empted (dead-man stop).
"""

from __future__ import annotations

import asyncio
import itertools
import json
import logging
import secrets
from dataclasses import dataclass
from importlib import resources
from typing import Any

from fastapi import FastAPI, Request, WebSocket, WebSocketDisconnect
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse
from fastapi.staticfiles import StaticFiles

from ..errors import PupperError
from .access import CLIENT_HEADER, TOKEN_HEADER, Access, ConsoleLimits
from .session import ConsoleError, ConsoleSession

__all__ = ["create_app", "ConsoleLimits", "TOKEN_HEADER", "CLIENT_HEADER"]

log = logging.getLogger("pupper_bt")


def _error(status: int, message: str) -> JSONResponse:
    return JSONResponse({"error": message}, status_code=status)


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
        """A new page: it watches (control is taken, never given: see :meth:`take`)."""
        client = _Client(f"c{next(self._ids)}-{secrets.token_hex(4)}", ws, now_s)
        self.clients[client.id] = client
        return client

    def take(self, client: _Client) -> bool:
        """``client`` asked for control: it gets it if nobody has it. True if it controls now."""
        if self.controller is None and client.id in self.clients:
            self.controller = client.id
            log.info("console: page %s took control", client.id)
        return self.controller == client.id

    def leave_control(self) -> None:
        log.info("console: page %s released control", self.controller)
        self.controller = None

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
    latest: dict[str, Any] = {"texts": None}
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
            # Drawn in the config's colour for the state, as the RViz marker is.
            pose["colour"] = session.robot.config.colour(str(pose.get("state")))
        return {"type": "frame", "seq": seq, "t": clock.now(), "pose": pose,
                "run": session.snapshot(), "running": session.running,
                "controller": room.controller is not None, "pages": len(room.clients)}

    async def deadman(late_s: float) -> None:
        """Stop a run whose controlling page is gone or silent.

        Silence is measured where the beats are read, so it counts only time this loop could
        read them: a tick that woke ``late_s`` behind its deadline (the loop was busy with other
        sockets) allows that much more, and before deciding the loop reads what is already
        waiting. A busy server then never stops the robot for a page that kept beating."""
        if not session.running:
            return
        controller = room.clients.get(room.controller or "")
        if controller is None:
            session.request_stop("dead-man stop: no page controls the robot")
            return
        if clock.now() - controller.last_seen_s <= limits.deadman_s + late_s:
            return
        for _ in range(3):   # the socket's waiting beats: read by the loop, then by its task
            await asyncio.sleep(0)
        if session.running and room.controller == controller.id and \
                clock.now() - controller.last_seen_s > limits.deadman_s + late_s:
            log.info("console: page %s silent for %.2f s", controller.id,
                     clock.now() - controller.last_seen_s)
            session.request_stop("dead-man stop: the controlling page stopped answering")

    async def ticker() -> None:
        """One loop for frames and the dead-man check, at ``frame_hz`` on absolute deadlines
        (the event loop's own monotonic clock), so the rate does not drift with the work done.
        Each frame is encoded once (twice: for the controller and for watchers), not per page."""
        period = 1.0 / limits.frame_hz
        loop = asyncio.get_running_loop()
        next_s = loop.time()
        for seq in itertools.count():
            late_s = max(0.0, loop.time() - next_s)
            try:
                data = frame(seq)
                latest["texts"] = {mine: json.dumps({**data, "you_control": mine})
                                   for mine in (True, False)}
                woken, latest["event"] = latest["event"], asyncio.Event()
                woken.set()
                await deadman(late_s)
            except Exception:  # this loop is the dead-man watchdog: it must outlive any bug
                log.exception("console: live-view tick failed")
            next_s = max(next_s + period, loop.time() - period)  # after a stall: no burst of catch-up
            await asyncio.sleep(max(0.0, next_s - loop.time()))

    async def lifespan(app):
        session.open()
        latest["event"] = asyncio.Event()
        latest["texts"] = None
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
            raise ConsoleError("no page controls the robot: press Take control", status_code=409)
        if client != room.controller:
            raise ConsoleError("another page controls the robot: this one can only watch "
                               "(release control there, or close it, then press Take control)",
                               status_code=409)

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
                await ws.send_text(latest["texts"][room.controller == client.id])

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
                elif kind == "take":
                    room.take(client)
                elif kind == "release" and room.controller == client.id:
                    room.leave_control()
                    if session.running:
                        session.request_stop("control released during the run")
        except WebSocketDisconnect:
            pass
        except (KeyError, RuntimeError):  # a binary frame, or a socket torn down under us
            log.info("console: page %s sent something unusable, dropping it", client.id)
        finally:
            sending.cancel()
            if room.leave(client) and session.running:
                session.request_stop("dead-man stop: the controlling page disconnected")

    return Access(app, token=token, limits=limits,
                  in_control=lambda client_id: bool(client_id) and room.controller is not None
                  and secrets.compare_digest(client_id, room.controller))
