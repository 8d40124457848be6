"""The robot side of the console: a KarelPupper whose runs another thread can pre-empt and watch,
and a backend whose calls are serialised so the live view can read the pose while a plan runs."""

from __future__ import annotations

import logging
import threading
from typing import Any, Callable

from ..executive import Executive
from ..karel import KarelPupper

__all__ = ["ConsoleRobot", "LockedBackend"]

log = logging.getLogger("pupper_bt")


class ConsoleRobot(KarelPupper):
    """A KarelPupper whose runs can be pre-empted from another thread and watched tick by tick.

    ``on_tick(root, now_s)`` runs in the worker thread after every tick; ``request_stop()`` wakes
    the current executive at once. Same connect/run bookkeeping as :meth:`KarelPupper.run_tree`.
    """

    def __init__(self, *args: Any, on_tick: Callable[[Any], None] | None = None, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.on_tick = on_tick
        self._executive: Executive | None = None

    def connect(self) -> None:
        """Reach the robot now (the ROS 2 backend waits for a subscriber); idempotent."""
        if not self._connected:
            self.backend.connect()
            self._connected = True

    def run_tree(self, root):
        self.connect()
        self._first_event = len(self.backend.events)
        self.last_report = None
        self._executive = Executive(backend=self.backend, clock=self.clock, rate_hz=self._rate_hz,
                                    on_tick=self.on_tick)
        try:
            report = self._executive.run(root)
        finally:
            self._executive = None
        self.last_report = report
        if not report.ok:
            log.warning("plan %s: %s", report.status, report.reason)
        return report

    def request_stop(self) -> None:
        executive = self._executive
        if executive is not None:
            executive.request_stop()


class LockedBackend:
    """The backend, with its calls serialised by one lock.

    The executive drives the backend from the worker thread while the live view reads the
    simulator's pose from the event loop; the kinematic model is not thread-safe, so both take
    this lock. ``connect()`` is not locked: the ROS 2 backend may wait seconds for a subscriber.
    """

    def __init__(self, inner: Any) -> None:
        self._inner = inner
        self.lock = threading.RLock()

    @property
    def inner(self) -> Any:
        return self._inner

    @property
    def name(self) -> str:
        return self._inner.name

    @property
    def events(self) -> tuple[str, ...]:
        with self.lock:
            return self._inner.events

    def connect(self) -> None:
        self._inner.connect()

    def start(self, command, spec=None) -> None:
        with self.lock:
            self._inner.start(command, spec)

    def poll(self, command):
        with self.lock:
            return self._inner.poll(command)

    def cancel(self, command) -> None:
        with self.lock:
            self._inner.cancel(command)

    def stop(self) -> None:
        with self.lock:
            self._inner.stop()

    def close(self) -> None:
        with self.lock:
            self._inner.close()

    def describe(self) -> dict:
        describe = getattr(self._inner, "describe", None)
        with self.lock:
            return describe() if callable(describe) else {}

    def pose(self) -> dict | None:
        """The robot's pose as plain data (``x_m``, ``y_m``, ``theta_rad``, ``state``), or None.

        From the in-process simulator, or from what the ROS 2 simulator last published on
        ``pupper/sim_state`` (a real robot reports none)."""
        with self.lock:
            if hasattr(self._inner, "model"):
                return self._inner.pose.to_dict()
        bridge = getattr(self._inner, "bridge", None)
        state = getattr(bridge, "sim_state", None) if bridge is not None else None
        return dict(state) if isinstance(state, dict) else None

    def __getattr__(self, name: str) -> Any:
        return getattr(self._inner, name)
