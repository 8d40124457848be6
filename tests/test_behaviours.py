"""Timed command behaviours on the fake clock: duration, timeout + STOP fallback, pre-emption."""

from __future__ import annotations

import py_trees
import pytest
from py_trees.common import Status

from pupper_bt import Command, CommandAction, Executive, build_tree, load_config
from tests.fakes import ExplodesOn, NeverFinishes


def tick_until_done(root, clock, *, step_s=0.05, max_ticks=1000):
    for _ in range(max_ticks):
        root.tick_once()
        if root.status in (Status.SUCCESS, Status.FAILURE):
            return root.status
        clock.advance(step_s)
    raise AssertionError("tree never finished")


def test_command_runs_for_its_duration_then_succeeds(clock, backend, config):
    spec = config.spec(Command.MOVE_FORWARD)
    action = CommandAction(Command.MOVE_FORWARD, spec=spec, backend=backend, clock=clock)
    action.tick_once()
    assert action.status == Status.RUNNING
    assert backend.events == ("move forward",)
    clock.advance(spec.duration_s - 0.01)
    action.tick_once()
    assert action.status == Status.RUNNING
    clock.advance(0.01)
    action.tick_once()
    assert action.status == Status.SUCCESS
    assert action.outcome.status == "SUCCESS"
    assert action.outcome.elapsed_s == pytest.approx(spec.duration_s)


def test_plan_runs_commands_in_order(clock, backend, lines):
    root = build_tree(["STAND", "MOVE_FORWARD", "TURN_LEFT", "WAVE"], backend=backend, clock=clock)
    assert tick_until_done(root, clock) == Status.SUCCESS
    assert lines == [
        "[MOCK PUPPER] stand", "[MOCK PUPPER] move forward",
        "[MOCK PUPPER] turn left", "[MOCK PUPPER] wave",
    ]


def test_timeout_runs_stop_and_the_rest_of_the_plan_never_runs(clock, lines):
    backend = NeverFinishes(clock=clock, echo=lines.append)
    root = build_tree(["SIT", "WAVE", "STAND"], backend=backend, clock=clock)
    report = Executive(backend=backend, clock=clock).run(root)
    assert report.status == "FAILURE"
    assert backend.events == ("sit", "stop")          # STOP fallback ran, WAVE/STAND never started
    assert [o.status for o in report.outcomes] == ["FAILURE", "NOT_RUN", "NOT_RUN"]
    timeout_s = load_config().spec(Command.SIT).timeout_s
    assert "timed out" in report.outcomes[0].reason
    assert report.outcomes[0].elapsed_s == pytest.approx(timeout_s, abs=0.06)
    assert "SIT" in report.reason


def test_backend_failure_is_a_failure_status_not_an_exception(clock, lines):
    backend = ExplodesOn(command=Command.TURN_LEFT, exc=ConnectionError("link lost"),
                         clock=clock, echo=lines.append)
    report = Executive(backend=backend, clock=clock).run(
        build_tree(["MOVE_FORWARD", "TURN_LEFT", "SIT"], backend=backend, clock=clock))
    assert report.status == "FAILURE"
    assert backend.events == ("move forward", "turn left", "stop")
    assert "link lost" in report.failed.reason


def test_start_that_raises_fails_and_stops(clock, lines):
    class RefusesToStart(NeverFinishes):
        def _send_start(self, command, spec):
            raise RuntimeError("motor driver offline")

    backend = RefusesToStart(clock=clock, echo=lines.append)
    report = Executive(backend=backend, clock=clock).run(
        build_tree(["STAND", "SIT"], backend=backend, clock=clock))
    assert report.status == "FAILURE"
    assert backend.events[-1] == "stop"
    assert "motor driver offline" in report.outcomes[0].reason
    assert report.outcomes[1].status == "NOT_RUN"


def test_preemption_reaches_the_backend_stop(clock, backend):
    root = build_tree(["MOVE_FORWARD", "SIT"], backend=backend, clock=clock)
    root.tick_once()
    clock.advance(0.3)
    root.tick_once()
    assert backend.events == ("move forward",)
    root.stop(Status.INVALID)                          # e.g. a new command or Ctrl+C
    assert backend.events == ("move forward", "stop")
    action = next(b for b in root.iterate() if isinstance(b, CommandAction))
    assert action.outcome.status == "PREEMPTED"


def test_completed_action_is_not_cancelled_when_tree_is_reset(clock, backend):
    root = build_tree(["WAVE"], backend=backend, clock=clock)
    assert tick_until_done(root, clock) == Status.SUCCESS
    root.stop(Status.INVALID)
    assert backend.events == ("wave",)


def test_trees_build_without_touching_the_backend(clock, lines):
    backend = NeverFinishes(clock=clock, echo=lines.append)
    root = build_tree(["MOVE_FORWARD"] * 8, backend=backend, clock=clock)
    assert len(list(root.iterate())) > 8
    assert backend.events == () and lines == []


def test_guard_shape_is_action_then_stop_fallback(clock, backend):
    root = build_tree(["SIT"], backend=backend, clock=clock)
    guard = root.children[0]
    assert isinstance(guard, py_trees.composites.Selector)
    assert isinstance(guard.children[0], CommandAction)
    assert isinstance(guard.children[1], py_trees.decorators.SuccessIsFailure)
