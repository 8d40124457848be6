"""The tick loop always leaves the robot stopped: interrupts, exceptions, stop requests."""

from __future__ import annotations

import pytest

from pupper_bt import Command, Executive, build_tree
from tests.fakes import ExplodesOn


def test_keyboard_interrupt_mid_motion_stops_robot_then_propagates(clock, lines):
    backend = ExplodesOn(command=Command.MOVE_FORWARD, exc=KeyboardInterrupt(), clock=clock,
                         echo=lines.append)
    root = build_tree(["STAND", "MOVE_FORWARD", "SIT"], backend=backend, clock=clock)
    with pytest.raises(KeyboardInterrupt):
        Executive(backend=backend, clock=clock).run(root)
    assert backend.events == ("stand", "move forward", "stop")
    assert lines[-1] == "[MOCK PUPPER] stop"


def test_exception_in_a_tick_hook_still_stops_robot(clock, backend):
    def on_tick(root):
        if clock.now() > 0.4:
            raise RuntimeError("display crashed")

    root = build_tree(["TURN_RIGHT", "SIT"], backend=backend, clock=clock)
    with pytest.raises(RuntimeError, match="display crashed"):
        Executive(backend=backend, clock=clock, on_tick=on_tick).run(root)
    assert backend.events == ("turn right", "stop")


def test_request_stop_preempts_at_next_tick(clock, backend):
    executive = Executive(backend=backend, clock=clock)

    def on_tick(root):
        if clock.now() >= 0.5:
            executive.request_stop()

    executive._on_tick = on_tick
    report = executive.run(build_tree(["MOVE_BACKWARD", "WAVE"], backend=backend, clock=clock))
    assert report.status == "PREEMPTED"
    assert backend.events == ("move backward", "stop")
    assert [o.status for o in report.outcomes] == ["PREEMPTED", "NOT_RUN"]


def test_successful_run_reports_timing_and_adds_no_extra_stop(clock, backend):
    report = Executive(backend=backend, clock=clock, rate_hz=10).run(
        build_tree(["TURN_LEFT", "SIT"], backend=backend, clock=clock))
    assert report.ok and report.failed is None
    assert report.events == ("turn left", "sit")
    assert report.elapsed_s == pytest.approx(2.0, abs=0.11)
    assert all(o.status == "SUCCESS" for o in report.outcomes)


def test_explicit_stop_command_runs_once(clock, backend):
    report = Executive(backend=backend, clock=clock).run(
        build_tree(["MOVE_BACKWARD", "STOP"], backend=backend, clock=clock))
    assert report.ok
    assert backend.events == ("move backward", "stop")


def test_rate_must_be_positive(clock, backend):
    with pytest.raises(ValueError):
        Executive(backend=backend, clock=clock, rate_hz=0)


def test_request_stop_wakes_a_wall_clock_wait_at_once():
    import threading

    from pupper_bt import MonotonicClock

    clock = MonotonicClock()
    event = threading.Event()
    threading.Timer(0.01, event.set).start()
    started = clock.now()
    assert clock.wait(event, 30.0) is True            # would take 30 s if the event were ignored
    assert clock.now() - started < 25.0
