"""On the real robot every plan is shown with its travel and rotation and needs a person's yes."""

from __future__ import annotations

import io

from pupper_bt.commands import load_config
from pupper_bt.pipeline import Turn
from pupper_bt.sanitize import Plan, sanitize_commands
from pupper_bt.supervise import Supervisor, plan_summary

CONFIG = load_config().for_robot("pupper-v3")


def turn(*names):
    return Turn("text", "x", sanitize_commands("\n".join(names), config=CONFIG))


def test_the_summary_shows_travel_rotation_and_time():
    line = plan_summary(["STAND", "MOVE_FORWARD", "TURN_LEFT", "SIT"], CONFIG)
    assert line.startswith("STAND, MOVE_FORWARD, TURN_LEFT, SIT - travel 0.40 m, rotation 0.80 rad")
    assert line.endswith(f"about {2.0 + 1.0 + 1.0 + 394 / 40 + 1.0:.1f} s")


def test_yes_runs_the_plan_and_no_turns_it_into_stop():
    asked, out = [], io.StringIO()
    yes = Supervisor(config=CONFIG, ask=lambda t: asked.append(t.plan.names) or True, out=out)
    kept = yes.review(turn("STAND", "MOVE_FORWARD"))
    assert kept.plan.names == ["STAND", "MOVE_FORWARD"] and Supervisor.confirmed(kept)
    assert asked == [["STAND", "MOVE_FORWARD"]]
    assert out.getvalue().startswith("On the real robot: STAND, MOVE_FORWARD - travel 0.40 m")
    no = Supervisor(config=CONFIG, ask=lambda t: False, out=io.StringIO())
    refused = no.review(turn("STAND", "MOVE_FORWARD"))
    assert refused.plan.names == ["STOP"] and "not confirmed" in refused.plan.reason
    assert not Supervisor.confirmed(refused)


def test_a_stop_or_a_refusal_is_not_asked_about():
    def never(_turn):
        raise AssertionError("asked")

    quiet = Supervisor(config=CONFIG, ask=never, out=io.StringIO())
    assert quiet.review(turn("STOP")).plan.names == ["STOP"]
    refused = Turn("text", "x", Plan.stop("unsafe"))
    assert quiet.review(refused) is refused


def test_karel_pupper_real_asks_before_each_method_and_a_no_runs_stop(clock):
    from pupper_bt import KarelPupper, MockBackend

    asked = []
    backend = MockBackend(clock=clock, config=CONFIG, echo=None)
    answers = iter([True, False])
    robot = KarelPupper("real", backend=backend, clock=clock, config=CONFIG,
                        ask=lambda q: asked.append(q.plan.names) or next(answers))
    assert robot.stand().ok
    report = robot.move_forward()
    assert not report.ok and "not confirmed (MOVE_FORWARD)" in report.reason
    assert robot.stop().ok  # a bare STOP is not asked about
    assert asked == [["STAND"], ["MOVE_FORWARD"]]
    assert backend.events == ("stand", "stop", "stop")  # the refused MOVE_FORWARD ran STOP only


def test_karel_pupper_real_with_nobody_to_ask_is_refused_before_connecting(clock, monkeypatch):
    import pytest

    from pupper_bt import InputError, KarelPupper, MockBackend
    from pupper_bt.supervise import NOT_INTERACTIVE

    monkeypatch.setattr("sys.stdin", io.StringIO("y\n"))  # piped, not a terminal
    backend = MockBackend(clock=clock, config=CONFIG, echo=None)
    robot = KarelPupper("real", backend=backend, clock=clock, config=CONFIG)
    with pytest.raises(InputError, match="stdin is not a terminal") as caught:
        robot.stand()
    assert str(caught.value) == NOT_INTERACTIVE
    assert not backend.events and not robot._connected
