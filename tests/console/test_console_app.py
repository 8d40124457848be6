"""The console's server side without a browser: the token, the size limits, who controls, what
needs confirming, and the session's history. FastAPI's TestClient, a fake clock, no sleeping."""

from __future__ import annotations

import json
from dataclasses import dataclass

import pytest

pytest.importorskip("fastapi", reason="pip install 'pupper_bt[console]'")
from fastapi.testclient import TestClient  # noqa: E402

from pupper_bt import FakeClock, KarelPupper, MockBackend, RuleParser  # noqa: E402
from pupper_bt.console import ConsoleError, ConsoleSession, LockedBackend  # noqa: E402
from pupper_bt.console.__main__ import needs_token  # noqa: E402
from pupper_bt.console.app import ConsoleLimits, create_app  # noqa: E402
from pupper_bt.pipeline import Pipeline, Turn  # noqa: E402

LOCAL = "http://127.0.0.1:8080"  # the Host the console answers to without a token


@pytest.fixture
def session(tmp_path):
    clock = FakeClock()
    (tmp_path / "history.jsonl").write_text(json.dumps({"text": "an older session", "status": "SUCCESS",
                                                        "commands": ["SIT"]}) + "\n")
    backend = LockedBackend(MockBackend(clock=clock, echo=None))
    robot = KarelPupper(backend=backend, clock=clock)
    pipeline = Pipeline(parser=RuleParser(), robot=robot, history=tmp_path / "history.jsonl")
    session = ConsoleSession(pipeline=pipeline, clock=clock)
    session.open()
    return session


def _wait(session: ConsoleSession) -> None:
    if session._worker is not None:
        session._worker.join(timeout=10)


def test_only_the_default_loopback_host_goes_without_a_token():
    assert not needs_token("127.0.0.1") and not needs_token("localhost") and not needs_token("::1")
    assert needs_token("0.0.0.0") and needs_token("127.0.0.2") and needs_token("192.168.1.5")


def test_without_the_token_every_request_is_refused_with_how_to_fix_it(session):
    with TestClient(create_app(session, token="s3cret")) as client:
        refused = client.get("/")
        assert refused.status_code == 403 and "?token=" in refused.json()["error"]
        assert client.get("/api/history").status_code == 403
        assert client.get("/?token=wrong").status_code == 403
        assert client.get("/api/state", headers={"X-Console-Token": "s3cret"}).status_code == 200
        page = client.get("/?token=s3cret")
        assert page.status_code == 200 and "STOP" in page.text
        # the cookie it set lets the page's own assets through
        assert client.get("/static/console.js").status_code == 200


def test_oversized_or_wrong_uploads_get_one_clear_line(session):
    limits = ConsoleLimits(max_body_bytes=100, max_audio_bytes=1000)
    with TestClient(create_app(session, limits=limits), base_url=LOCAL) as client:
        big = client.post("/api/plan", content=json.dumps({"text": "x" * 200}))
        assert big.status_code == 413 and "send one short command" in big.json()["error"]
        clip = client.post("/api/audio", content=b"\0" * 2000, headers={"Content-Type": "audio/webm"})
        assert clip.status_code == 413 and "record a shorter command" in clip.json()["error"]


WS = LOCAL.replace("http", "ws") + "/ws"


def _frame(ws) -> dict:
    while True:
        message = ws.receive_json()
        if message["type"] == "frame":
            return message


def _until(ws, predicate) -> dict:
    for _ in range(200):
        frame = _frame(ws)
        if predicate(frame):
            return frame
    raise AssertionError("the live view never showed it")


def test_nobody_is_given_control_a_page_takes_it(session):
    with TestClient(create_app(session), base_url=LOCAL) as client:
        with client.websocket_connect(WS) as first, client.websocket_connect(WS) as second:
            hello_1, hello_2 = first.receive_json(), second.receive_json()
            assert hello_1["controller"] is False and hello_2["controller"] is False
            assert _frame(first)["controller"] is False          # the first page only watches
            nobody = client.post("/api/plan", json={"text": "sit"},
                                 headers={"X-Console-Client": hello_1["client"]})
            assert nobody.status_code == 409 and "press Take control" in nobody.json()["error"]
            first.send_text('{"type": "take"}')
            assert _until(first, lambda f: f["you_control"])["controller"] is True
            second.send_text('{"type": "take"}')                # taken already: refused
            assert _until(second, lambda f: f["controller"])["you_control"] is False
            with client.websocket_connect(WS) as third:         # the controller leaves ...
                third.receive_json()
                first.close()
                frame = _until(third, lambda f: not f["controller"])
                assert frame["you_control"] is False            # ... nobody is given control
                assert _frame(second)["you_control"] is False
                third.send_text('{"type": "take"}')
                assert _until(third, lambda f: f["you_control"])["controller"] is True
                third.send_text('{"type": "release"}')
                assert _until(third, lambda f: not f["controller"])["you_control"] is False


def test_the_controlling_page_plans_and_runs_the_others_watch(session):
    with TestClient(create_app(session), base_url=LOCAL) as client:
        with client.websocket_connect(WS) as first, client.websocket_connect(WS) as second:
            hello_1, hello_2 = first.receive_json(), second.receive_json()
            first.send_text('{"type": "take"}')
            _until(first, lambda f: f["you_control"])
            watcher = client.post("/api/plan", json={"text": "sit"},
                                  headers={"X-Console-Client": hello_2["client"]})
            assert watcher.status_code == 409 and "only watch" in watcher.json()["error"]
            headers = {"X-Console-Client": hello_1["client"]}
            planned = client.post("/api/plan", json={"text": "turn left and sit"}, headers=headers)
            assert planned.status_code == 200
            plan = planned.json()["plan"]
            assert plan["commands"] == ["TURN_LEFT", "SIT"] and plan["runnable"]
            assert planned.json()["run"] is None          # nothing runs before Run
            wrong = client.post("/api/audio", content=b"abc", headers={**headers, "Content-Type": "text/plain"})
            assert wrong.status_code == 415
            assert client.post("/api/run", json={"turn_id": "1"}, headers=headers).status_code == 400
            started = client.post("/api/run", json={"turn_id": plan["turn_id"]}, headers=headers)
            assert started.status_code == 200
            _wait(session)
            assert session.snapshot()["status"] == "SUCCESS"
            again = client.post("/api/run", json={"turn_id": plan["turn_id"]}, headers=headers)
            assert again.status_code == 404               # a plan runs once per Run press


@dataclass(frozen=True)
class _UnverifiedTurn(Turn):
    """A model plan that was not verified (the lead's Turn.needs_confirmation, as a front end sees it)."""

    needs_confirmation: bool = True


def test_an_unverified_plan_never_runs_without_a_run_press(session):
    planned = session.pipeline.plan_text("move forward")
    turn = _UnverifiedTurn(**{f: getattr(planned, f) for f in planned.__dataclass_fields__})
    view = session._keep(turn)
    assert view.needs_confirmation
    with pytest.raises(ConsoleError, match="must be confirmed"):
        session.run(view.turn_id, confirmed=False)
    assert session.robot.backend.events == ()
    session.run(view.turn_id, confirmed=True)
    _wait(session)
    assert session.robot.backend.events == ("move forward",)


def test_history_is_this_sessions_utterances_and_a_replay_always_asks(session):
    refused = session.plan_text("jump over the moon")
    assert not refused.runnable and refused.turn.plan.names == ["STOP"]
    view = session.plan_text("sit")
    session.run(view.turn_id, confirmed=True)
    _wait(session)
    history = session.history()
    assert [(h["text"], h["status"]) for h in history] == [("jump over the moon", "REFUSED"), ("sit", "SUCCESS")]
    with pytest.raises(ConsoleError, match="no plan that can run"):
        session.replay(0)
    replay = session.replay(1)
    assert replay.needs_confirmation and replay.turn.plan.names == ["SIT"]
    with pytest.raises(ConsoleError, match="must be confirmed"):
        session.run(replay.turn_id, confirmed=False)


def test_plans_never_run_are_logged_when_the_console_closes(session):
    session.plan_text("wave")
    session.close()
    assert [(h["text"], h["status"]) for h in session.history()] == [("wave", "NOT_RUN")]


def test_stop_with_nothing_running_still_stops_the_robot(session):
    assert session.request_stop() is False
    assert session.robot.backend.events == ("stop",)


def test_other_web_sites_and_other_host_names_are_refused(session):
    with TestClient(create_app(session), base_url=LOCAL) as client:
        assert client.get("/api/state").status_code == 200
        foreign = client.post("/api/stop", json={}, headers={"Origin": "http://evil.example"})
        assert foreign.status_code == 403 and "not allowed" in foreign.json()["error"]
        rebound = client.get("/api/state", headers={"Host": "evil.example:8080"})
        assert rebound.status_code == 403 and "only to 127.0.0.1" in rebound.json()["error"]
        with pytest.raises(Exception):
            with client.websocket_connect(LOCAL.replace("http", "ws") + "/ws", headers={"Origin": "http://evil.example"}) as ws:
                ws.receive_json()
        for origin in ("null", "https://127.0.0.1:8080", "http://127.0.0.1:8081"):
            refused = client.post("/api/stop", json={}, headers={"Origin": origin})
            assert refused.status_code == 403 and "not allowed" in refused.json()["error"], origin
        same = client.post("/api/stop", json={}, headers={"Origin": "http://127.0.0.1:8080"})
        assert same.status_code == 200


def test_a_client_over_its_request_rate_is_refused_but_stop_never_is(session):
    # A rate so low that no refill happens during the test: the burst, then refusals.
    limits = ConsoleLimits(requests_per_s_per_client=0.001, request_burst=2, refusal_delay_s=0.0)
    with TestClient(create_app(session, limits=limits), base_url=LOCAL) as client:
        assert [client.get("/api/state").status_code for _ in range(2)] == [200, 200]
        refused = client.get("/api/state")
        assert refused.status_code == 429 and "too many requests from testclient" in refused.json()["error"]
        assert client.post("/api/stop", json={}).status_code == 200
