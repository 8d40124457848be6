"""The Backend contract: what a behaviour tree needs from a robot.

A backend is the only thing that moves the robot. Its surface is the lab's KarelPupper API
(``stand() sit() wave() move_forward() move_backward() turn_left() turn_right() stop()``) plus the
three calls a timed, pre-emptible action needs:

* ``start(command)``: begin the action and return at once;
* ``poll(command)``: RUNNING, DONE or FAILED (never blocks);
* ``cancel(command)``: the action was pre-empted; the robot must end up stopped.

``stop()`` is the emergency path: zero velocity plus the STOP high-level command. It must be safe
to call at any time, any number of times, and must not raise.

Backends read time from an injected clock, so the same backend runs on a fake clock in tests.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from enum import Enum
from typing import Any, Protocol, runtime_checkable

from ..clock import Clock
from ..commands import Command, CommandConfig, CommandSpec, load_config

__all__ = ["ActionState", "Progress", "Backend", "BaseBackend", "ensure_stopped"]

log = logging.getLogger("pupper_bt")


class ActionState(str, Enum):
    RUNNING = "RUNNING"
    DONE = "DONE"
    FAILED = "FAILED"


@dataclass(frozen=True)
class Progress:
    """What ``poll()`` says about the action in progress."""

    state: ActionState
    message: str = ""


@runtime_checkable
class Backend(Protocol):
    name: str

    @property
    def events(self) -> tuple[str, ...]:
        """Every action sent to the robot, in order (``"move forward"``, ``"stop"``, ...)."""
        ...

    def connect(self) -> None:
        """Reach the robot; raise BackendError with what to do if it is not there."""
        ...

    def start(self, command: Command, spec: CommandSpec | None = None) -> None: ...

    def poll(self, command: Command) -> Progress: ...

    def cancel(self, command: Command) -> None: ...

    def stop(self) -> None: ...

    def close(self) -> None: ...

    def describe(self) -> dict[str, Any]:
        """What the utterance record should say about this robot after a run (its pose, the
        topics it used); ``{}`` when there is nothing to add."""
        ...


def ensure_stopped(backend: Backend) -> None:
    """Send ``stop()`` unless the last thing the backend did was stop (no duplicate STOP lines)."""
    events = backend.events
    if not events or events[-1] != "stop":
        backend.stop()


@dataclass
class _Active:
    command: Command
    spec: CommandSpec
    started_at: float
    done: bool = False


class BaseBackend:
    """Shared bookkeeping for backends: the event log, the action timer and the KarelPupper methods.

    Subclasses implement the three hooks ``_send_start``, ``_send_end`` (a motion ran its duration:
    zero the velocity) and ``_send_stop``. An action is DONE once ``duration_s`` has passed on the
    backend's clock; subclasses with real feedback override ``poll``.
    """

    name = "base"

    def __init__(self, *, clock: Clock, config: CommandConfig | None = None) -> None:
        self._clock = clock
        self._config = config if config is not None else load_config()
        self._events: list[str] = []
        self._active: _Active | None = None

    # -- contract ---------------------------------------------------------------------------
    @property
    def events(self) -> tuple[str, ...]:
        return tuple(self._events)

    @property
    def config(self) -> CommandConfig:
        return self._config

    def connect(self) -> None:
        """Nothing to reach by default."""

    def describe(self) -> dict[str, Any]:
        """Nothing to add to the record by default."""
        return {}

    def start(self, command: Command, spec: CommandSpec | None = None) -> None:
        command = Command(command)
        spec = spec if spec is not None else self._config.spec(command)
        self._active = _Active(command, spec, self._clock.now())
        self._events.append(command.spoken)
        log.debug("%s: start %s", self.name, command)
        if spec.kind == "stop":
            self._send_stop()
        else:
            self._send_start(command, spec)

    def poll(self, command: Command) -> Progress:
        active = self._active
        if active is None or active.command != command:
            return Progress(ActionState.FAILED, f"{command} is not running on the {self.name} backend")
        if active.done:
            return Progress(ActionState.DONE)
        if self._clock.now() - active.started_at >= active.spec.duration_s:
            active.done = True
            if active.spec.kind == "motion":
                self._send_end(command, active.spec)
            return Progress(ActionState.DONE)
        return Progress(ActionState.RUNNING)

    def cancel(self, command: Command) -> None:
        """A pre-empted action ends with the robot stopped, whatever the action was."""
        log.info("%s: %s cancelled, stopping", self.name, command)
        self.stop()

    def stop(self) -> None:
        self._active = None
        self._events.append("stop")
        try:
            self._send_stop()
        except Exception:  # stop() is called from finally-blocks: it must not mask the cause
            log.exception("%s: stop failed", self.name)

    def close(self) -> None:
        """Release resources; the robot has already been stopped by the executive."""

    # -- the lab's KarelPupper API ----------------------------------------------------------
    def stand(self) -> None:
        self.start(Command.STAND)

    def sit(self) -> None:
        self.start(Command.SIT)

    def wave(self) -> None:
        self.start(Command.WAVE)

    def move_forward(self) -> None:
        self.start(Command.MOVE_FORWARD)

    def move_backward(self) -> None:
        self.start(Command.MOVE_BACKWARD)

    def turn_left(self) -> None:
        self.start(Command.TURN_LEFT)

    def turn_right(self) -> None:
        self.start(Command.TURN_RIGHT)

    # -- hooks ------------------------------------------------------------------------------
    def _send_start(self, command: Command, spec: CommandSpec) -> None:
        raise NotImplementedError

    def _send_end(self, command: Command, spec: CommandSpec) -> None:
        """A motion ran its full duration: bring the velocity to zero."""

    def _send_stop(self) -> None:
        raise NotImplementedError

    def __enter__(self):
        self.connect()
        return self

    def __exit__(self, *exc) -> None:
        self.stop()
        self.close()
