"""The console against hostile or careless clients, on a real ``python -m pupper_bt.console`` on
loopback: foreign origins (``null``, another scheme), bodies in every framing from a raw socket,
the token kept out of logs and of the address bar, connection caps (WebSocket watchers too),
and, in Debian's chromium, an 8-command tree that stays readable and a canvas with a scale."""

from __future__ import annotations

import json
import queue
import struct

import pytest

from tests.console import rawclient
from tests.console.conftest import ConsoleServer
from tests.console.test_console_browser import WAIT_MS, _plan, _status, take_control

PLAN_HEAD = ("POST /api/plan HTTP/1.1\nHost: {host}\nContent-Type: application/json\n"
             "X-Console-Client: nobody")
BIG = json.dumps({"text": "sit " * 5000}).encode()   # 20 kB: over the 16 kB limit
SMALL = json.dumps({"text": "sit"}).encode()


def _error(response: rawclient.Response) -> str:
    return json.loads(response.body)["error"]


@pytest.mark.parametrize("name, head, body, status, says", [
    ("Content-Length over the limit: refused before the body is sent",
     PLAN_HEAD + f"\nContent-Length: {len(BIG)}", b"", 413, "over the limit"),
    ("chunked over the limit",
     PLAN_HEAD + "\nTransfer-Encoding: chunked", rawclient.chunked(BIG), 413, "over the limit"),
    ("a small Content-Length in front of a big chunked body",
     PLAN_HEAD + "\nContent-Length: 15\nTransfer-Encoding: chunked", rawclient.chunked(BIG), 400, ""),
    ("chunked under the limit reaches the route (which wants a controller)",
     PLAN_HEAD + "\nTransfer-Encoding: chunked", rawclient.chunked(SMALL), 409, "Take control"),
    ("Content-Length under the limit reaches the route",
     PLAN_HEAD + f"\nContent-Length: {len(SMALL)}", SMALL, 409, "Take control"),
])
def test_bodies_are_limited_whatever_the_framing(console_server, name, head, body, status, says):
    before = len(console_server.records())
    response = rawclient.request(console_server.base, head, body)
    assert response.status == status, (name, response)
    if says:
        assert says in _error(response), name
    assert len(console_server.records()) == before   # nothing was planned


def test_null_and_other_scheme_origins_are_foreign_for_control_and_the_live_view(console_server):
    host, port = rawclient.address(console_server.base)
    stop = "POST /api/stop HTTP/1.1\nHost: {host}\nContent-Length: 2\nOrigin: %s"
    for origin in ("null", f"https://{host}:{port}", f"http://{host}:{port + 1}", "http://evil.example"):
        refused = rawclient.request(console_server.base, stop % origin, b"{}")
        assert refused.status == 403 and "not allowed" in _error(refused), origin
        ws = rawclient.websocket(console_server.base, origin=origin)
        try:
            assert ws.status == 403, origin     # refused at the handshake: no frame is ever sent
        finally:
            ws.close()
    own = f"http://{host}:{port}"
    assert rawclient.request(console_server.base, stop % own, b"{}").status == 200
    ws = rawclient.websocket(console_server.base, origin=own)
    try:
        assert ws.status == 101 and json.loads(ws.frame()[1])["type"] == "hello"
    finally:
        ws.close()


def test_connections_are_capped_per_client_and_in_total_but_stop_never_is(tmp_path):
    server = ConsoleServer("--backend", "mock", "--parser", "rules", "--no-voice",
                           history=tmp_path / "history.jsonl")
    sockets: list[rawclient.WebSocketClient] = []
    try:
        hellos = []

        def watcher(source: str) -> tuple[int, str] | None:
            ws = rawclient.websocket(server.base, source=source)
            sockets.append(ws)
            assert ws.status == 101
            opcode, payload = ws.frame()
            if opcode == 0x8:
                return struct.unpack("!H", payload[:2])[0], payload[2:].decode()
            hellos.append(json.loads(payload))
            return None                     # accepted: its first frame is the hello

        assert all(watcher("127.0.0.1") is None for _ in range(8))    # 8 per client
        sockets[0].send_text('{"type": "take"}')                      # one of them controls
        while not json.loads(sockets[0].frame()[1]).get("you_control"):
            pass
        code, reason = watcher("127.0.0.1")
        assert code == 1013 and "too many connections from 127.0.0.1" in reason
        for source in ("127.0.0.2", "127.0.0.3", "127.0.0.4"):        # 32 in total
            assert all(watcher(source) is None for _ in range(8)), source
        code, reason = watcher("127.0.0.5")
        assert code == 1013 and "32 connections open, its limit" in reason
        busy = rawclient.request(server.base, "GET /api/state HTTP/1.1\nHost: {host}", source="127.0.0.5")
        assert busy.status == 503 and "close some of its pages" in _error(busy)
        stopped = rawclient.request(server.base, "POST /api/stop HTTP/1.1\nHost: {host}\n"
                                    "Content-Length: 2", b"{}", source="127.0.0.5")
        assert stopped.status == 200      # STOP is never capped
        planned = rawclient.request(server.base, PLAN_HEAD.replace("nobody", hellos[0]["client"]) +
                                    f"\nContent-Length: {len(SMALL)}", SMALL, source="127.0.0.5")
        assert planned.status == 200, planned   # nor is the page in control
        assert json.loads(planned.body)["plan"]["commands"] == ["SIT"]
        anyone = rawclient.request(server.base, PLAN_HEAD.replace("nobody", hellos[1]["client"]) +
                                   f"\nContent-Length: {len(SMALL)}", SMALL, source="127.0.0.5")
        assert anyone.status == 503             # a watcher's id is no pass
    finally:
        for ws in sockets:
            ws.close()
    try:
        # The server frees the slots as the sockets close: a new watcher gets in again.
        for _ in range(100):
            ws = rawclient.websocket(server.base, source="127.0.0.5")
            accepted = ws.close_code() is None
            ws.close()
            if accepted:
                break
            server.process.poll()
        assert accepted
    finally:
        server.close()


def test_the_token_is_never_logged_and_leaves_the_address_bar(browser, tmp_path):
    server = ConsoleServer("--backend", "mock", "--parser", "rules", "--host", "127.0.0.2",
                           "--no-voice", "-v", history=tmp_path / "history.jsonl")
    try:
        token = server.url.split("?token=", 1)[1]
        context = browser.new_context()
        page = context.new_page()
        assert page.goto(server.url).status == 200
        page.wait_for_function("!location.search.includes('token')", timeout=WAIT_MS)
        assert token not in page.url
        take_control(page)
        _plan(page, "sit")
        page.reload()                       # the cookie, not the URL, carries the token now
        take_control(page)
        _plan(page, "wave")
        assert page.inner_text("#commands") == "WAVE" and token not in page.url
        context.close()
    finally:
        server.close()
    logged = [*server.stderr]
    while True:
        try:
            logged.append(server.lines.get_nowait())
        except queue.Empty:
            break
    text = "".join(logged)
    assert '"GET /?token=<redacted> HTTP/1.1" 200' in text     # the access log was on (-v)
    assert "/ws" in text and "POST /api/plan" in text
    assert token not in text


def test_an_eight_command_tree_stays_readable_and_follows_the_run(browser, console_server):
    context = browser.new_context(viewport={"width": 1280, "height": 900})
    page = context.new_page()
    try:
        page.goto(console_server.url)
        take_control(page)
        _plan(page, "turn left, turn right, turn left, turn right, turn left, turn right, "
                    "turn left and wave")
        assert len(page.inner_text("#commands").split(", ")) == 8
        sizes = page.evaluate("""Array.from(document.querySelectorAll('#tree svg text'), (t) =>
            parseFloat(t.getAttribute('font-size')) * t.ownerSVGElement.getScreenCTM().a)""")
        assert len(sizes) >= 33 and min(sizes) >= 11, sorted(sizes)[:3]
        page.click("#zoom-out")             # smaller on request, and back
        page.click("#zoom-in")
        page.click("#run")
        # The running command is scrolled into the tree's view, whichever it is.
        for command in (1, 8):
            page.wait_for_function(f"document.querySelector('#current').textContent !== '–' && "
                                   f"document.querySelectorAll('#tree g.node.st-SUCCESS').length >= "
                                   f"{(command - 1) * 2}", timeout=WAIT_MS)
            visible = page.evaluate("""(() => {
                const n = Array.from(document.querySelectorAll('#tree g.node.st-RUNNING')).pop();
                if (!n) return null;
                const a = document.querySelector('#tree').getBoundingClientRect(), b = n.getBoundingClientRect();
                return b.left >= a.left - 1 && b.right <= a.right + 1 && b.top >= a.top - 1 && b.bottom <= a.bottom + 1;
            })()""")
            assert visible in (True, None)
        _status(page, "SUCCESS")
    finally:
        context.close()


def test_the_canvas_shows_a_scale_in_metres(browser, console_server):
    context = browser.new_context()
    page = context.new_page()
    try:
        page.goto(console_server.url)
        page.wait_for_function("window.consoleStats.scaleBar !== null", timeout=WAIT_MS)
        bar = page.evaluate("window.consoleStats.scaleBar")
        assert bar["label"] in ("5 cm", "10 cm", "20 cm", "50 cm", "1 m", "2 m", "5 m", "10 m")
        assert bar["px"] == pytest.approx(bar["metres"] * bar["pxPerM"])
        assert 480 / 10 <= bar["px"] <= 480 / 5       # long enough to read, short enough to fit
        # Drawn: the bar's pixels are dark, the canvas beside it is not.
        dark = page.evaluate(f"""(() => {{
            const g = document.querySelector('#canvas').getContext('2d');
            const on = g.getImageData({bar['x0'] + bar['px'] / 2}, {bar['y0']}, 1, 1).data;
            const off = g.getImageData({bar['x0'] + bar['px'] / 2}, {bar['y0'] - 20}, 1, 1).data;
            return [on[3] > 200 && on[0] < 90, off[3] === 0 || off[0] > 200];
        }})()""")
        assert dark == [True, True]
    finally:
        context.close()
