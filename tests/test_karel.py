"""KarelPupper as a front end drives it from another thread: the tick callback, a stop that holds,
the same answers whoever calls (the web console has no copy of its own)."""

from __future__ import annotations

import pytest

import pupper_bt.karel as karel
from pupper_bt import Command, KarelPupper, MockBackend
from pupper_bt.executive import Executive


@pytest.fixture
def robot(clock):
    return KarelPupper(backend=MockBackend(clock=clock, echo=None), clock=clock)


def test_on_tick_sees_every_tick_of_the_run(robot):
    seen = []
    robot.on_tick = lambda root: seen.append(root.status.value)
    report = robot.run([Command.MOVE_FORWARD])
    assert report.ok and len(seen) >= 2 and seen[-1] == "SUCCESS" and seen[0] == "RUNNING"


def test_request_stop_says_whether_a_plan_was_running(robot):
    assert robot.request_stop() is False      # nothing running: nothing to pre-empt
    answers = []

    def on_tick(root):
        if not answers:
            answers.append(robot.request_stop())

    robot.on_tick = on_tick
    report = robot.run([Command.MOVE_FORWARD, Command.SIT])
    assert answers == [True] and report.status == "PREEMPTED"
    assert robot.backend.events[-1] == "stop" and "sit" not in robot.backend.events
    assert robot.request_stop() is False      # the run is over


def test_a_stop_that_lands_before_the_first_tick_is_not_lost(robot, monkeypatch):
    """Another thread's stop arriving between the run's start and the executive's loop (which
    forgets older requests) still pre-empts the plan."""

    class StopArrivesFirst(Executive):
        def run(self, root):
            assert robot.request_stop() is True   # a run is in progress from run_tree's start
            return super().run(root)

    monkeypatch.setattr(karel, "Executive", StopArrivesFirst)
    report = robot.run([Command.MOVE_FORWARD, Command.TURN_LEFT])
    assert report.status == "PREEMPTED", report
    assert "turn left" not in robot.backend.events and robot.backend.events[-1] == "stop"


def test_connect_is_idempotent_and_runs_need_no_second_connect(clock):
    class Counting(MockBackend):
        connects = 0

        def connect(self):
            Counting.connects += 1
            super().connect()

    robot = KarelPupper(backend=Counting(clock=clock, echo=None), clock=clock)
    robot.connect()
    robot.connect()
    assert robot.stand().ok and Counting.connects == 1
