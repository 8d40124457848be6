"""The tick loop: runs a tree to completion on an injected clock and always leaves the robot stopped.

``Executive.run(root)`` ticks at ``rate_hz`` until the root succeeds or fails. Whatever ends the run
early (Ctrl+C, SIGTERM turned into an exception by the caller, ``request_stop()`` from another
thread, an exception anywhere) first stops the tree, so the running behaviour's ``terminate()``
cancels its command, then calls the backend's ``stop()``, then lets the error propagate.
"""

from __future__ import annotations

import logging
import threading
from dataclasses import dataclass, field
from typing import Callable

import py_trees
from py_trees.common import Status

from .backends.base import Backend, ensure_stopped
from .behaviours import CommandAction, CommandOutcome
from .clock import Clock

__all__ = ["ExecutionReport", "Executive"]

log = logging.getLogger("pupper_bt")


@dataclass(frozen=True)
class ExecutionReport:
    """How a run ended. ``status``: SUCCESS, FAILURE or PREEMPTED."""

    status: str
    outcomes: tuple[CommandOutcome, ...]
    events: tuple[str, ...]
    ticks: int
    elapsed_s: float
    reason: str = ""
    extra: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "SUCCESS"

    @property
    def failed(self) -> CommandOutcome | None:
        """The first command that did not succeed, if any."""
        for outcome in self.outcomes:
            if outcome.status in ("FAILURE", "PREEMPTED"):
                return outcome
        return None


def _actions(root: py_trees.behaviour.Behaviour) -> list[CommandAction]:
    return sorted(
        (b for b in root.iterate() if isinstance(b, CommandAction)), key=lambda a: a.index
    )


class Executive:
    """Tick a tree at ``rate_hz`` on ``clock`` against ``backend``.

    ``on_tick(root)`` is called after every tick (for live displays); keep it cheap.
    """

    def __init__(
        self,
        *,
        backend: Backend,
        clock: Clock,
        rate_hz: float = 20.0,
        on_tick: Callable[[py_trees.behaviour.Behaviour], None] | None = None,
    ) -> None:
        if rate_hz <= 0:
            raise ValueError("rate_hz must be positive")
        self.backend = backend
        self.clock = clock
        self.period_s = 1.0 / rate_hz
        self._on_tick = on_tick
        self._stop_requested = threading.Event()

    def request_stop(self) -> None:
        """Pre-empt the running plan at the next tick (safe to call from any thread or handler)."""
        self._stop_requested.set()

    def run(self, root: py_trees.behaviour.Behaviour) -> ExecutionReport:
        self._stop_requested.clear()
        started = self.clock.now()
        # A backend may serve many runs (the lab's loop): report only this run's events.
        first_event = len(self.backend.events)
        ticks = 0
        status = "FAILURE"
        reason = ""
        try:
            while True:
                if self._stop_requested.is_set():
                    root.stop(Status.INVALID)
                    status, reason = "PREEMPTED", "stop requested"
                    break
                root.tick_once()
                ticks += 1
                if self._on_tick is not None:
                    self._on_tick(root)
                if root.status in (Status.SUCCESS, Status.FAILURE):
                    status = root.status.value
                    break
                # Wake at once on request_stop(), not at the next tick.
                self.clock.wait(self._stop_requested, self.period_s)
        except BaseException as exc:
            log.warning("run interrupted by %s: stopping the robot", type(exc).__name__)
            try:
                root.stop(Status.INVALID)
            finally:
                ensure_stopped(self.backend)
            raise
        if status != "SUCCESS":
            ensure_stopped(self.backend)
        outcomes = []
        for action in _actions(root):
            outcome = action.outcome or CommandOutcome(action.index, action.command, "NOT_RUN")
            outcomes.append(outcome)
        failed = next((o for o in outcomes if o.status in ("FAILURE", "PREEMPTED")), None)
        if failed is not None and not reason:
            reason = f"{failed.command} (command {failed.index + 1}): {failed.reason}"
        return ExecutionReport(
            status=status,
            outcomes=tuple(outcomes),
            events=tuple(self.backend.events[first_event:]),
            ticks=ticks,
            elapsed_s=self.clock.now() - started,
            reason=reason,
        )
