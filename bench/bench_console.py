"""Web console latencies, measured through a real page in Debian's chromium.

Run: .venv/bin/python bench/bench_console.py [--trials N]   (needs the ``console`` extra and
chromium; about 30 s for N=10)

Serves the console in this process (uvicorn in a thread, the in-process simulator paced on the
wall clock, the rule parser) so that the browser's actions and the backend's calls are timed on
one MonotonicClock. Per trial:

* STOP:      the page's STOP handler running (a click on the button, or Escape, alternately)
             while a MOVE_FORWARD runs -> ``backend.stop()`` is called. The page sends STOP over
             its WebSocket; the executive is woken at once and cancels the command. The page's
             timestamp is placed on this process's clock by a round-trip offset estimate (its
             error is printed). Also shown from the moment Playwright's ``click()`` was called,
             which adds Playwright's own input dispatch (tens of ms). Target: under 100 ms median.
* Run:       the page's Run handler -> the backend starts the first command (``backend.start``),
             and -> the page draws a moved pose (both on the page's clock).
* dead-man:  closing the controlling page mid-run -> ``backend.stop()``. Promise: under 0.5 s.
* frames:    live-view frames the page received per second, while idle and while running.
* flood:     the controlling page (127.0.0.1) runs the long plan while another process opens 50
             watcher WebSockets (all from 127.0.0.2, then from 50 loopback addresses: 50
             "clients") and floods the console with requests from 8 threads; a run ended by a dead-man stop is a false one (the
             page kept beating). Printed: false dead-man stops per run, watchers let in/refused,
             requests answered, frames/s the controlling page still got. Target: 0 false stops.
"""

from __future__ import annotations

import argparse
import base64
import json
import logging
import os
import selectors
import shutil
import socket
import statistics
import subprocess
import sys
import threading
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from urllib.parse import urlsplit

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import uvicorn  # noqa: E402
from playwright.sync_api import sync_playwright  # noqa: E402

from pupper_bt.backends.sim import SimBackend  # noqa: E402
from pupper_bt.clock import MonotonicClock  # noqa: E402
from pupper_bt import KarelPupper  # noqa: E402
from pupper_bt.console import ConsoleSession, LockedBackend  # noqa: E402
from pupper_bt.console.__main__ import _bind, server_config  # noqa: E402
from pupper_bt.console.app import ConsoleLimits, create_app  # noqa: E402
from pupper_bt.parsers.rules import RuleParser  # noqa: E402
from pupper_bt.pipeline import Pipeline  # noqa: E402

LONG_PLAN = "move forward and move forward and move forward and move forward"
WAIT_MS = 15_000


class TimedSim(SimBackend):
    """The in-process simulator, noting when start() and stop() are called."""

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.starts: list[float] = []
        self.stops: list[float] = []

    def start(self, command, spec=None) -> None:
        self.starts.append(self._clock.now())
        super().start(command, spec)

    def stop(self) -> None:
        self.stops.append(self._clock.now())
        super().stop()


def serve(clock: MonotonicClock) -> tuple[TimedSim, ConsoleSession, str, uvicorn.Server, threading.Thread]:
    sim = TimedSim(clock=clock)
    robot = KarelPupper(backend=LockedBackend(sim), clock=clock)
    session = ConsoleSession(pipeline=Pipeline(parser=RuleParser(), robot=robot, history=False), clock=clock)
    limits = ConsoleLimits()
    sock = _bind("127.0.0.1", 0)
    server = uvicorn.Server(server_config(create_app(session, limits=limits, info={"backend": "sim"}),
                                          limits=limits))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    while not server.started:
        clock.sleep(0.01)
    return sim, session, f"http://127.0.0.1:{sock.getsockname()[1]}/", server, thread


def open_page(browser, url: str):
    page = browser.new_page()
    page.goto(url)
    page.wait_for_selector("#take:not([hidden])", timeout=WAIT_MS)
    page.click("#take")   # nobody is given control: a page asks for it
    page.wait_for_selector("#role.ok", timeout=WAIT_MS)
    return page


def start_long_plan(page) -> None:
    page.fill("#text", LONG_PLAN)
    page.click("#plan")
    page.wait_for_function("!document.querySelector('#run').disabled", timeout=WAIT_MS)
    page.click("#run")
    page.wait_for_function("document.querySelector('#current').textContent === 'MOVE_FORWARD'",
                           timeout=WAIT_MS)


def wait_for(predicate, clock: MonotonicClock, timeout_s: float = 5.0) -> None:
    deadline = clock.now() + timeout_s
    while not predicate():
        if clock.now() > deadline:
            raise RuntimeError("timed out waiting for the backend")
        clock.sleep(0.001)


def summary(name: str, values_ms: list[float]) -> dict:
    values = sorted(values_ms)
    result = {"n": len(values), "median_ms": statistics.median(values), "max_ms": values[-1],
              "p90_ms": values[min(len(values) - 1, int(0.9 * len(values)))]}
    print(f"{name:<40} median {result['median_ms']:6.1f} ms   p90 {result['p90_ms']:6.1f} ms   "
          f"max {result['max_ms']:6.1f} ms   (n={result['n']})")
    return result


def page_clock(page, clock: MonotonicClock) -> tuple[float, float]:
    """(offset_s, uncertainty_s): page performance.now()/1000 - offset_s = our clock.now().

    Taken from the quickest of 20 round trips, so an event the page timestamps (the STOP click
    handler running) can be placed on this process's clock to within ``uncertainty_s``."""
    best = None
    for _ in range(20):
        before = clock.now()
        page_s = page.evaluate("performance.now()") / 1000.0
        after = clock.now()
        if best is None or after - before < best[1] * 2:
            best = (page_s - (before + after) / 2, (after - before) / 2)
    return best


def frames_per_s(page, clock: MonotonicClock, seconds: float) -> float:
    first = page.evaluate("[window.consoleStats.frames, performance.now()]")
    clock.sleep(seconds)
    last = page.evaluate("[window.consoleStats.frames, performance.now()]")
    return (last[0] - first[0]) * 1000.0 / (last[1] - first[1])


# ---- the flood: another process, so its work does not hold this one's GIL ----------------------

def _ws_handshake(host: str, port: int, source: str) -> socket.socket | None:
    """A watcher WebSocket from ``source``; None if the console refused it (closed at once)."""
    sock = socket.socket()
    sock.settimeout(10)
    sock.bind((source, 0))
    sock.connect((host, port))
    key = base64.b64encode(os.urandom(16)).decode()
    sock.sendall((f"GET /ws HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\n"
                  f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                  "Sec-WebSocket-Version: 13\r\n\r\n").encode())
    data = b""
    while b"\r\n\r\n" not in data:
        chunk = sock.recv(4096)
        if not chunk:
            return None
        data += chunk
    rest = data.split(b"\r\n\r\n", 1)[1]
    if not data.startswith(b"HTTP/1.1 101"):
        sock.close()
        return None
    while len(rest) < 1:
        rest += sock.recv(4096)
    if rest[0] & 0x0F == 0x8:   # a close frame first: over the cap
        sock.close()
        return None
    sock.setblocking(False)
    return sock


def flood_child(url: str, watchers: int, spread: bool, requesters: int, duration_s: float) -> None:
    """Open ``watchers`` WebSockets that read every frame, and ``requesters`` threads each sending
    requests back to back on new connections; print one JSON line of counts at the end."""
    clock = MonotonicClock()
    parts = urlsplit(url)
    host, port = parts.hostname, parts.port
    # Never from 127.0.0.1, the controlling page's address: the flood is someone else.
    sources = [f"127.0.0.{3 + i}" if spread else "127.0.0.2" for i in range(watchers)]
    with ThreadPoolExecutor(max_workers=max(1, watchers)) as pool:   # refused ones wait: in parallel
        sockets = list(pool.map(lambda source: _ws_handshake(host, port, source), sources))
    accepted = [s for s in sockets if s is not None]
    senders = [f"127.0.0.{3 + n}" if spread else "127.0.0.2" for n in range(requesters)]
    print("ready", flush=True)
    statuses: Counter[str] = Counter()
    end_s = clock.now() + duration_s

    def reader() -> None:
        selector = selectors.DefaultSelector()
        for sock in accepted:
            selector.register(sock, selectors.EVENT_READ)
        while clock.now() < end_s:
            for key, _ in selector.select(timeout=0.1):
                try:
                    key.fileobj.recv(65536)
                except (BlockingIOError, ConnectionError):
                    pass

    requests = [b"GET /api/history HTTP/1.1\r\nHost: %s\r\nConnection: close\r\n\r\n",
                b"GET /api/state HTTP/1.1\r\nHost: %s\r\nConnection: close\r\n\r\n",
                b"POST /api/plan HTTP/1.1\r\nHost: %s\r\nConnection: close\r\n"
                b"Content-Type: application/json\r\nContent-Length: 15\r\n\r\n{\"text\": \"sit\"}"]

    def requester(n: int) -> None:
        i = n
        while clock.now() < end_s:
            i += 1
            try:
                with socket.create_connection((host, port), timeout=10,
                                              source_address=(senders[n], 0)) as sock:
                    sock.sendall(requests[i % len(requests)] % f"{host}:{port}".encode())
                    answer = sock.recv(64)
                    statuses[answer[9:12].decode() or "closed"] += 1
                    while sock.recv(65536):
                        pass
            except OSError as exc:
                statuses[type(exc).__name__] += 1

    threads = [threading.Thread(target=reader)] + [threading.Thread(target=requester, args=(n,))
                                                    for n in range(requesters)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    print(json.dumps({"watchers_accepted": len(accepted), "watchers_refused": watchers - len(accepted),
                      "responses": dict(statuses), "duration_s": duration_s}), flush=True)


def flood_trial(page, session, clock: MonotonicClock, url: str, *, spread: bool, runs: int,
                watchers: int = 50) -> dict:
    """The long plan ``runs`` times from the controlling ``page`` under ``watchers`` and a flood."""
    run_s = 4.5
    child = subprocess.Popen([sys.executable, __file__, "--flood", url, "--flood-watchers", str(watchers),
                              *(["--flood-spread"] if spread else []),
                              "--flood-s", str(runs * (run_s + 1.5) + 5)],
                             stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "ready"
        false_stops, outcomes, fps = 0, [], []
        gaps_ms = []
        for _ in range(runs):
            start_long_plan(page)
            page.evaluate("window.consoleStats.maxBeatGapMs = 0")
            first = page.evaluate("[window.consoleStats.frames, performance.now()]")
            wait_for(lambda: not session.running, clock, timeout_s=15)
            last = page.evaluate("[window.consoleStats.frames, performance.now()]")
            fps.append((last[0] - first[0]) * 1000.0 / (last[1] - first[1]))
            gaps_ms.append(page.evaluate("window.consoleStats.maxBeatGapMs"))
            run = session.snapshot()
            outcomes.append(run["status"])
            false_stops += run["status"] == "PREEMPTED" and "dead-man" in (run["reason"] or "")
        counts = json.loads(child.stdout.readline())
    finally:
        child.wait(timeout=60)
    served = sum(v for k, v in counts["responses"].items() if k.isdigit())
    return {"runs": runs, "false_deadman": false_stops, "outcomes": outcomes,
            "fps_min": round(min(fps), 1), "page_beat_gap_max_ms": round(max(gaps_ms)), **counts,
            "requests_per_s": round(served / counts["duration_s"], 1)}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--trials", type=int, default=10)
    p.add_argument("--json", action="store_true", help="also print the results as one JSON object")
    p.add_argument("--flood-runs", type=int, default=5, help="long-plan runs under each flood (default 5)")
    p.add_argument("--flood", metavar="URL", help=argparse.SUPPRESS)   # the flood's own process
    p.add_argument("--flood-watchers", type=int, default=50, help=argparse.SUPPRESS)
    p.add_argument("--flood-spread", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--flood-s", type=float, default=30.0, help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.flood:
        flood_child(args.flood, args.flood_watchers, args.flood_spread, 8, args.flood_s)
        return 0
    logging.getLogger("pupper_bt").setLevel(logging.ERROR)  # each pre-emption logs a warning
    chromium = shutil.which("chromium")
    if chromium is None:
        print("error: Debian's chromium is needed: apt-get install chromium", file=sys.stderr)
        return 2
    clock = MonotonicClock()
    sim, session, url, server, thread = serve(clock)
    results: dict = {}
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
            page = open_page(browser, url)
            idle_fps = frames_per_s(page, clock, 2.0)

            offset_s, uncertainty_s = page_clock(page, clock)
            stop_ms, run_ms, moved_ms, running_fps, click_ms = [], [], [], [], []
            for trial in range(args.trials):
                page.fill("#text", LONG_PLAN)
                page.click("#plan")
                page.wait_for_function("!document.querySelector('#run').disabled", timeout=WAIT_MS)
                starts = len(sim.starts)
                page.click("#run")
                wait_for(lambda: len(sim.starts) > starts, clock)
                pressed_s = page.evaluate("window.consoleStats.runPressedAt") / 1000.0 - offset_s
                run_ms.append((sim.starts[starts] - pressed_s) * 1000)
                page.wait_for_function("window.consoleStats.firstMotionAt !== null", timeout=WAIT_MS)
                moved_ms.append(page.evaluate(
                    "window.consoleStats.firstMotionAt - window.consoleStats.runPressedAt"))
                if trial == 0:
                    running_fps.append(frames_per_s(page, clock, 2.0))
                page.wait_for_timeout(200)
                stops = len(sim.stops)
                called = clock.now()
                if trial % 2:
                    page.keyboard.press("Escape")
                else:
                    page.click("#stop")
                wait_for(lambda: len(sim.stops) > stops, clock)
                pressed_s = page.evaluate("window.consoleStats.stopSentAt") / 1000.0 - offset_s
                stop_ms.append((sim.stops[stops] - pressed_s) * 1000)
                click_ms.append((sim.stops[stops] - called) * 1000)
                page.wait_for_function(
                    "document.querySelector('#run-status').textContent === 'PREEMPTED'", timeout=WAIT_MS)
            page.close()

            deadman_ms = []
            for _ in range(max(3, args.trials // 3)):
                page = open_page(browser, url)
                start_long_plan(page)
                stops = len(sim.stops)
                pressed = clock.now()
                page.close()
                wait_for(lambda: len(sim.stops) > stops, clock)
                deadman_ms.append((sim.stops[stops] - pressed) * 1000)
                clock.sleep(0.3)  # the server notices the page is gone before the next one opens

            flood = {}
            page = open_page(browser, url)
            for name, spread, watchers in (("50 watchers from one client", False, 50),
                                           ("50 watchers from 50 clients", True, 50),
                                           ("no watchers, requests from 8 clients", True, 0)):
                flood[name] = flood_trial(page, session, clock, url, spread=spread,
                                          runs=args.flood_runs, watchers=watchers)
            page.close()
            browser.close()
        print(f"console bench, {args.trials} trials, sim backend in real time, rule parser, chromium")
        print(f"(page events placed on this clock to within {uncertainty_s * 1000:.1f} ms)")
        results["stop"] = summary("STOP pressed in page -> backend.stop()", stop_ms)
        results["stop_playwright"] = summary("  same, from Playwright's click() call", click_ms)
        results["run"] = summary("Run pressed in page -> backend.start()", run_ms)
        results["moved"] = summary("Run pressed in page -> moved pose drawn", moved_ms)
        results["deadman"] = summary("page closed mid-run -> backend.stop()", deadman_ms)
        results["fps"] = {"idle": round(idle_fps, 1), "running": round(running_fps[0], 1)}
        print(f"{'live view frames per second':<40} idle {idle_fps:5.1f}   running {running_fps[0]:5.1f}"
              f"   (server sends {ConsoleLimits().frame_hz:g})")
        for name, f in flood.items():
            print(f"flood, {name}: false dead-man stops {f['false_deadman']}/{f['runs']} runs\n "
                  f"   watchers in {f['watchers_accepted']}, refused {f['watchers_refused']}"
                  f"   {f['requests_per_s']:.0f} requests/s answered {f['responses']}\n "
                  f"  page's frames/s >= {f['fps_min']:.1f}"
                  f"   page's longest beat gap {f['page_beat_gap_max_ms']} ms")
        results["flood"] = flood
        if args.json:
            print(json.dumps(results))
    finally:
        server.should_exit = True
        thread.join(timeout=10)
    return 0


if __name__ == "__main__":
    sys.exit(main())
