"""The robot side of the console: a backend whose calls are serialised, so the live view can read
the pose while a plan runs. The robot itself is a plain :class:`~pupper_bt.KarelPupper` (its
``on_tick`` feeds the live view, its ``request_stop()`` works from the event loop)."""

from __future__ import annotations

import logging
import threading
from typing import Any

__all__ = ["LockedBackend"]

log = logging.getLogger("pupper_bt")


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
