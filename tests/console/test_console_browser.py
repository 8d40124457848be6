"""The web console in a real browser: Debian's chromium, driven by Playwright, against a real
``python -m pupper_bt.console`` process on 127.0.0.1 with the in-process simulator in real time.

Each test checks in the page's DOM what a person would see, and in the utterance log what the
robot was told. Timings (STOP latency, frame rate) are measured in bench/bench_console.py.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import urllib.error
import urllib.request
import pytest

from tests.conftest import ROOT, subprocess_env

from tests.console.conftest import ConsoleServer

WAIT_MS = 15_000


@pytest.fixture
def page(browser, console_server):
    context = browser.new_context(viewport={"width": 1280, "height": 900})
    page = context.new_page()
    page.goto(console_server.url)
    take_control(page)
    yield page
    context.close()
    _wait_for_no_controller(console_server)


def take_control(page) -> None:
    """Press Take control (nobody is given control: a page asks for it) and wait until it has it."""
    page.wait_for_selector("#take:not([hidden])", timeout=WAIT_MS)
    page.click("#take")
    page.wait_for_selector("#role.ok", timeout=WAIT_MS)


def _state(server: ConsoleServer) -> dict:
    with urllib.request.urlopen(server.base + "api/state", timeout=5) as response:
        return json.load(response)


def _wait_for_no_controller(server: ConsoleServer) -> None:
    """After a page closed: the server has noticed (so the next page takes control)."""
    pause = threading.Event()
    for _ in range(200):
        if not _state(server)["controller"]:
            return
        pause.wait(0.05)
    raise AssertionError("the closed page still controls the console after 10 s")


def _plan(page, text: str) -> None:
    page.fill("#text", text)
    page.click("#plan")
    page.wait_for_function("document.querySelector('#commands').textContent !== '–'",
                           timeout=WAIT_MS)


def _status(page, expected: str) -> None:
    """Wait until the run of the plan on show has ``expected`` status (a new page first shows the
    robot's previous run)."""
    page.wait_for_function(
        f"document.querySelector('#run-status').textContent === '{expected}' && "
        "document.querySelector('#run-status').dataset.turn === "
        "document.querySelector('#commands').dataset.turn", timeout=WAIT_MS)


def test_typed_command_shows_the_plan_runs_on_run_and_draws_the_trail(page, console_server, tmp_path):
    _plan(page, "walk forward, then turn left and sit")
    assert page.inner_text("#commands") == "MOVE_FORWARD, TURN_LEFT, SIT"
    assert page.inner_text("#transcript") == "typed: “walk forward, then turn left and sit”"
    assert "MOVE_FORWARD" in page.inner_text("#raw")
    assert page.inner_text("#reason") == "–"
    # root + 3 x (selector, action, "then fail the plan", STOP fallback)
    assert page.locator("#tree svg g.node").count() == 13
    trail_before = float(page.inner_text("#trail-length"))
    assert page.is_enabled("#run")
    page.wait_for_timeout(300)
    assert page.inner_text("#run-status") == "idle"  # nothing runs before Run is pressed

    page.click("#run")
    # While it runs: the running node is highlighted in the tree, with the time left.
    page.wait_for_selector("#tree g.node.st-RUNNING", timeout=WAIT_MS)
    page.wait_for_function("/s left/.test(document.querySelector('#time-left').textContent)",
                           timeout=WAIT_MS)
    # The README's screenshot: the walk drawn, the turn running.
    page.wait_for_function("document.querySelector('#current').textContent === 'TURN_LEFT'",
                           timeout=WAIT_MS)
    shot = page.screenshot(path=str(tmp_path / "console.png"))
    assert shot[:8] == b"\x89PNG\r\n\x1a\n" and len(shot) > 10_000
    readme_image = ROOT / "docs" / "console.png"
    if os.environ.get("PUPPER_BT_UPDATE_SCREENSHOT") or not readme_image.exists():
        readme_image.parent.mkdir(exist_ok=True)
        readme_image.write_bytes(shot)   # the README's picture (committed; not rewritten every run)
    _status(page, "SUCCESS")
    trail = float(page.inner_text("#trail-length")) - trail_before
    assert 0.15 <= trail <= 0.25, trail       # 1 s at 0.2 m/s; turning on the spot adds nothing
    assert page.inner_text("#pose").endswith("SIT")
    assert page.locator("#tree g.node.st-SUCCESS").count() >= 7
    record = console_server.records()[-1]
    assert record["commands"] == ["MOVE_FORWARD", "TURN_LEFT", "SIT"]
    assert record["status"] == "SUCCESS"
    assert record["events"] == ["move forward", "turn left", "sit"]
    # The history shows it; clicking it loads the plan again but runs nothing until Run.
    item = page.locator("#history li").first
    item.wait_for(timeout=WAIT_MS)
    assert "SUCCESS" in item.inner_text()
    item.click()
    page.wait_for_function("document.querySelector('#verified').textContent.includes('replay')",
                           timeout=WAIT_MS)
    assert page.is_enabled("#run")
    page.wait_for_timeout(300)
    assert page.inner_text("#run-status") == "SUCCESS" and len(console_server.records()) == 1


def test_run_without_asking_runs_a_verified_plan_at_once(page, console_server):
    page.check("#autorun")
    _plan(page, "stand up")
    _status(page, "SUCCESS")
    assert console_server.records()[-1]["commands"] == ["STAND"]


def test_refused_request_never_moves_and_says_why(page, console_server):
    before = len(console_server.records())
    _plan(page, "jump over the table")
    assert page.inner_text("#commands") == "STOP"
    assert page.inner_text("#reason") != "–"
    assert page.is_disabled("#run")
    assert "error" in page.get_attribute("#message", "class")
    record = console_server.records()[-1]
    assert len(console_server.records()) == before + 1
    assert record["status"] == "REFUSED" and record["events"] == []


def test_stop_button_and_escape_preempt_the_plan(page, console_server):
    for press in ("button", "escape"):
        _plan(page, "move forward and move forward and move forward and move forward")
        page.click("#run")
        page.wait_for_function("document.querySelector('#current').textContent === 'MOVE_FORWARD'",
                               timeout=WAIT_MS)
        if press == "button":
            page.click("#stop")
        else:
            page.locator("body").press("Escape")
        _status(page, "PREEMPTED")
        assert "STOP pressed" in page.inner_text("#run-reason")
        assert page.inner_text("#current") == "–"
        record = console_server.records()[-1]
        assert record["status"] == "PREEMPTED"
        assert record["console"]["stopped_by"] == "STOP pressed"
        assert record["events"][-1] == "stop" and record["events"].count("move forward") < 4


def test_closing_the_controlling_page_is_a_dead_man_stop(browser, console_server):
    context = browser.new_context()
    controller = context.new_page()
    controller.goto(console_server.url)
    take_control(controller)
    watcher = context.new_page()
    watcher.goto(console_server.url)
    watcher.wait_for_function("document.querySelector('#role').textContent === 'watching'",
                              timeout=WAIT_MS)
    assert watcher.is_disabled("#text") and watcher.is_disabled("#plan")
    try:
        _plan(controller, "move forward and move forward and move forward and move forward")
        controller.click("#run")
        watcher.wait_for_function(
            "document.querySelector('#current').textContent === 'MOVE_FORWARD'", timeout=WAIT_MS)
        controller.close()
        watcher.wait_for_function(   # the watcher shows no plan of its own, only the robot's run
            "document.querySelector('#run-status').textContent === 'PREEMPTED'", timeout=WAIT_MS)
        assert "dead-man" in watcher.inner_text("#run-reason")
        record = console_server.records()[-1]
        assert record["status"] == "PREEMPTED" and record["events"][-1] == "stop"
        assert record["console"]["stopped_by"].startswith("dead-man stop")
        # Nobody controls now, and nobody is given control: the watcher, and a page opened now,
        # watch until one of them asks.
        watcher.wait_for_selector("#take:not([hidden])", timeout=WAIT_MS)
        newcomer = context.new_page()
        newcomer.goto(console_server.url)
        newcomer.wait_for_selector("#take:not([hidden])", timeout=WAIT_MS)
        watcher.wait_for_timeout(300)
        assert watcher.inner_text("#role") == "watching" and newcomer.inner_text("#role") == "watching"
        assert not _state(console_server)["controller"]
        watcher.click("#take")
        watcher.wait_for_selector("#role.ok", timeout=WAIT_MS)
        newcomer.wait_for_selector("#take", state="hidden", timeout=WAIT_MS)   # taken: it cannot take it
        assert newcomer.inner_text("#role") == "watching" and newcomer.is_disabled("#plan")
    finally:
        context.close()
        _wait_for_no_controller(console_server)


def test_spoken_command_through_the_fake_microphone(microphone_browser, console_server):
    context = microphone_browser.new_context()
    page = context.new_page()
    try:
        page.goto(console_server.url)
        take_control(page)
        page.locator("body").press("Escape")      # focus the page, not the text box; STOP is harmless
        page.keyboard.down("Space")
        page.wait_for_selector("#talk.recording", timeout=WAIT_MS)
        page.wait_for_timeout(2500)
        page.keyboard.up("Space")
        page.wait_for_function("document.querySelector('#transcript').textContent !== '–'",
                               timeout=60_000)
        heard = page.inner_text("#transcript").lower()
        assert "turn left" in heard and "sit" in heard, heard
        assert page.inner_text("#commands") == "TURN_LEFT, SIT"
        page.click("#run")
        _status(page, "SUCCESS")
        record = console_server.records()[-1]
        assert record["input"] == "audio" and record["events"] == ["turn left", "sit"]
        assert record["transcript"]["understood"] is True
    finally:
        context.close()
        _wait_for_no_controller(console_server)


def test_a_non_local_bind_needs_the_printed_token(browser, tmp_path):
    # 127.0.0.2 is not the default host, so it takes the same path as 0.0.0.0 while staying on
    # the loopback interface.
    server = ConsoleServer("--backend", "mock", "--parser", "rules", "--host", "127.0.0.2",
                           "--no-voice", history=tmp_path / "history.jsonl")
    try:
        assert "?token=" in server.url
        context = browser.new_context()
        page = context.new_page()
        response = page.goto(server.base)
        assert response.status == 403
        assert "needs its token" in page.inner_text("body")
        with pytest.raises(urllib.error.HTTPError) as refused:
            urllib.request.urlopen(server.base + "api/history", timeout=5)
        assert refused.value.code == 403
        assert page.goto(server.url).status == 200
        take_control(page)
        _plan(page, "sit")
        assert page.inner_text("#commands") == "SIT"
        context.close()
    finally:
        server.close()


def test_a_controlling_page_that_goes_offline_is_a_dead_man_stop(browser, console_server):
    context = browser.new_context()
    page = context.new_page()
    try:
        page.goto(console_server.url)
        take_control(page)
        _plan(page, "move forward and move forward and move forward and move forward")
        page.click("#run")
        page.wait_for_function("document.querySelector('#current').textContent === 'MOVE_FORWARD'",
                               timeout=WAIT_MS)
        before = len(console_server.records())
        context.set_offline(True)   # Wi-Fi lost: the heartbeat stops
        for _ in range(200):
            if len(console_server.records()) > before:
                break
            page.wait_for_timeout(50)
        record = console_server.records()[-1]
        assert record["status"] == "PREEMPTED", record
        assert record["console"]["stopped_by"].startswith("dead-man stop")
        assert record["events"].count("move forward") < 4 and record["events"][-1] == "stop"
    finally:
        context.close()
        _wait_for_no_controller(console_server)


def test_the_live_view_follows_the_ros2_simulator(browser, tmp_path):
    pytest.importorskip("rclpy", reason="pip install 'pupper_bt[ros2]'")
    # A private domain (the ROS 2 integration tests use 1..100) with localhost-only discovery.
    env = {"ROS_DOMAIN_ID": str(150 + os.getpid() % 80), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
           "PYTHONUNBUFFERED": "1"}
    sim = subprocess.Popen([sys.executable, "-m", "pupper_bt.sim", "--rate", "50"], cwd=ROOT,
                           env=subprocess_env(**env), stdin=subprocess.DEVNULL,
                           stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    server = None
    try:
        # Start the console once the simulator listens (the console waits only 5 s for it).
        assert "simulator started" in sim.stdout.readline()
        threading.Thread(target=sim.stdout.read, daemon=True).start()  # keep its pipe drained
        server = ConsoleServer("--backend", "ros2", "--parser", "rules", "--no-voice",
                               history=tmp_path / "history.jsonl", env=env)
        context = browser.new_context()
        page = context.new_page()
        page.goto(server.url)
        take_control(page)
        page.wait_for_function("/STAND$/.test(document.querySelector('#pose').textContent)",
                               timeout=WAIT_MS)   # the simulator's own report, over DDS
        _plan(page, "walk forward and sit")
        page.click("#run")
        _status(page, "SUCCESS")
        page.wait_for_function("/SIT$/.test(document.querySelector('#pose').textContent)",
                               timeout=WAIT_MS)
        assert 0.15 <= float(page.inner_text("#trail-length")) <= 0.25
        assert server.records()[-1]["events"] == ["move forward", "sit"]
        context.close()
    finally:
        if server is not None:
            server.close()
        sim.terminate()
        sim.wait(timeout=10)
