"""Robot commands as py_trees behaviours, each with a timeout and a STOP fallback.

A :class:`CommandAction` starts its command in ``initialise()``, polls the backend in ``update()``
(never blocking) and, when pre-empted, cancels it in ``terminate()`` so the robot stops. Time comes
from the injected clock, never from py_trees' own Timeout/Timer (they read the wall clock).

:func:`guarded` wraps an action with its fallback: if the action fails or times out the robot is
stopped and the wrapper FAILS, so the memory Sequence holding the plan ends there and the remaining
commands never run.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import py_trees
from py_trees.common import Status

from .backends.base import ActionState, Backend
from .clock import Clock
from .commands import Command, CommandSpec

__all__ = ["CommandOutcome", "CommandAction", "StopFallback", "guarded"]

log = logging.getLogger("pupper_bt")


@dataclass(frozen=True)
class CommandOutcome:
    """How one command of a plan ended. ``status`` is SUCCESS, FAILURE, PREEMPTED or NOT_RUN."""

    index: int
    command: Command
    status: str
    reason: str = ""
    elapsed_s: float = 0.0


class CommandAction(py_trees.behaviour.Behaviour):
    """One allowed command, run on a backend for its ``duration_s``, bounded by its ``timeout_s``.

    SUCCESS when the backend reports the action done; FAILURE when the backend reports failure,
    raises, or ``timeout_s`` passes first. The construction has no side effects: a tree of these
    can be built and rendered without a robot.
    """

    def __init__(
        self,
        command: Command,
        *,
        spec: CommandSpec,
        backend: Backend,
        clock: Clock,
        index: int = 0,
        name: str | None = None,
    ) -> None:
        super().__init__(name=name or command.value)
        self.command = Command(command)
        self.spec = spec
        self.index = index
        self._backend = backend
        self._clock = clock
        self._started_at: float | None = None
        self._start_error: str | None = None
        self.outcome: CommandOutcome | None = None

    def _elapsed(self) -> float:
        return 0.0 if self._started_at is None else self._clock.now() - self._started_at

    def initialise(self) -> None:
        self._started_at = self._clock.now()
        self._start_error = None
        self.outcome = None
        try:
            self._backend.start(self.command, self.spec)
        except Exception as exc:  # reported as FAILURE in update(): failures on the robot are statuses
            log.warning("%s: backend failed to start it: %s", self.command, exc)
            self._start_error = f"backend could not start {self.command}: {exc}"

    def update(self) -> Status:
        if self._start_error is not None:
            self.feedback_message = self._start_error
            return Status.FAILURE
        try:
            progress = self._backend.poll(self.command)
        except Exception as exc:
            log.warning("%s: backend poll failed, the command fails: %s", self.command, exc)
            self.feedback_message = f"backend failed during {self.command}: {exc}"
            return Status.FAILURE
        elapsed = self._elapsed()
        if progress.state is ActionState.DONE:
            self.feedback_message = f"done in {elapsed:.2f} s"
            return Status.SUCCESS
        if progress.state is ActionState.FAILED:
            self.feedback_message = progress.message or f"backend reported {self.command} failed"
            return Status.FAILURE
        if elapsed >= self.spec.timeout_s:
            self.feedback_message = (
                f"{self.command} timed out after {self.spec.timeout_s:.2f} s "
                f"(the backend never reported it done)"
            )
            return Status.FAILURE
        self.feedback_message = f"running {elapsed:.2f}/{self.spec.duration_s:.2f} s"
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        # py_trees calls terminate() before it updates self.status, so self.status is the old one.
        preempted = new_status == Status.INVALID and self.status == Status.RUNNING
        if preempted:
            log.info("%s pre-empted after %.2f s", self.command, self._elapsed())
            try:
                self._backend.cancel(self.command)
            except Exception:
                log.exception("%s: cancel failed, stopping", self.command)
                self._backend.stop()
            self.feedback_message = "pre-empted: robot stopped"
            status = "PREEMPTED"
        elif new_status in (Status.SUCCESS, Status.FAILURE):
            status = new_status.value
        else:
            return
        self.outcome = CommandOutcome(
            self.index, self.command, status, self.feedback_message, self._elapsed()
        )


class StopFallback(py_trees.behaviour.Behaviour):
    """Stops the robot at once. Runs when the command it guards failed; always SUCCEEDS."""

    def __init__(self, *, backend: Backend, name: str = "STOP (fallback)") -> None:
        super().__init__(name=name)
        self._backend = backend

    def update(self) -> Status:
        self._backend.stop()
        self.feedback_message = "robot stopped"
        return Status.SUCCESS


def guarded(action: CommandAction, *, backend: Backend) -> py_trees.behaviour.Behaviour:
    """``action`` or, if it fails, STOP and fail the plan.

    Selector(action, SuccessIsFailure(StopFallback)): the selector succeeds with the action;
    otherwise the stop runs and its success is turned into the failure that ends the plan.
    """
    fallback = py_trees.decorators.SuccessIsFailure(
        name="then fail the plan", child=StopFallback(backend=backend)
    )
    return py_trees.composites.Selector(
        name=f"{action.name} or STOP", memory=True, children=[action, fallback]
    )
