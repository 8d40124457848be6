"""Time, injected.

Every behaviour, backend and the executive read time from a :class:`Clock` passed in at
construction, never from ``time`` directly. This is the only module that touches ``time``: tests
swap in :class:`FakeClock` and tick whole trees, timeouts included, without sleeping.
"""

from __future__ import annotations

import threading
import time
from typing import Protocol, runtime_checkable

__all__ = ["Clock", "MonotonicClock", "FakeClock", "wall_time_iso", "monotonic_from_system_ns"]


@runtime_checkable
class Clock(Protocol):
    """Seconds on a monotonic timeline, and a way to wait on it."""

    def now(self) -> float:
        """Seconds since an arbitrary origin; never goes backwards."""
        ...

    def sleep(self, seconds: float) -> None:
        """Wait ``seconds`` on this clock (a fake clock just advances)."""
        ...


class MonotonicClock:
    """Wall-clock time for running on a real robot or a real simulator."""

    def now(self) -> float:
        return time.monotonic()

    def sleep(self, seconds: float) -> None:
        if seconds > 0:
            time.sleep(seconds)

    def wait(self, event: threading.Event, seconds: float) -> bool:
        """Sleep ``seconds`` or until ``event`` is set, whichever comes first (True if set)."""
        return event.wait(seconds) if seconds > 0 else event.is_set()

    def __repr__(self) -> str:
        return "MonotonicClock()"


class FakeClock:
    """A clock that moves only when told: ``advance()`` in tests, or ``sleep()`` from the executive.

    Used by the test-suite and by the mock and in-process sim backends, which have no physical
    reason to wait: a plan of ten one-second moves "runs" in microseconds with identical logic.
    """

    def __init__(self, start: float = 0.0) -> None:
        self._now = float(start)

    def now(self) -> float:
        return self._now

    def advance(self, seconds: float) -> None:
        if seconds < 0:
            raise ValueError("a clock cannot go backwards")
        self._now += seconds

    def sleep(self, seconds: float) -> None:
        if seconds > 0:
            self._now += seconds

    def __repr__(self) -> str:
        return f"FakeClock(now={self._now:.3f})"


def wall_time_iso() -> str:
    """The current UTC date and time, for records people read later (never for control)."""
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


def monotonic_from_system_ns(system_ns: int) -> float:
    """The MonotonicClock reading at the moment the system clock read ``system_ns``.

    For timestamps another component took on the wall clock (DDS stamps when a sample *arrived*),
    so the simulator can integrate from the arrival, not from when its callback got to run.
    """
    return time.monotonic() - (time.time_ns() - system_ns) / 1e9
