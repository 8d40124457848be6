"""Time, injected.

Every behaviour, backend and the executive read time from a :class:`Clock` passed in at
construction, never from ``time`` directly. This is the only module that touches ``time``: tests
swap in :class:`FakeClock` and tick whole trees, timeouts included, without sleeping.
"""

from __future__ import annotations

import threading
import time
from typing import Protocol, runtime_checkable

__all__ = ["Clock", "MonotonicClock", "FakeClock", "LockstepClock", "wall_time_iso", "monotonic_from_system_ns"]


@runtime_checkable
class Clock(Protocol):
    """Seconds on a monotonic timeline, and a way to wait on it."""

    def now(self) -> float:
        """Seconds since an arbitrary origin; never goes backwards."""
        ...

    def sleep(self, seconds: float) -> None:
        """Wait ``seconds`` on this clock (a fake clock just advances)."""
        ...

    def wait(self, event: threading.Event, seconds: float) -> bool:
        """Wait ``seconds`` or until ``event`` is set, whichever comes first; True if it is set.
        The executive waits between ticks with it, so a stop request cuts the wait short."""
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

    def wait(self, event: threading.Event, seconds: float) -> bool:
        """Nothing else can set ``event`` while simulated time jumps: True at once if it is set,
        else the time passes (as :meth:`sleep`) and it is looked at again."""
        if event.is_set():
            return True
        self.sleep(seconds)
        return event.is_set()

    def __repr__(self) -> str:
        return f"FakeClock(now={self._now:.3f})"


#: Sums of float steps drift (0.025 * 6 != 0.15): a wake-up this close to now is due.
_EPSILON_S = 1e-9


class _Follower:
    """One thread that follows a :class:`LockstepClock` (see :meth:`LockstepClock.enlist`)."""

    def __init__(self, clock: "LockstepClock") -> None:
        self._clock = clock

    def __enter__(self) -> "_Follower":
        self._clock._bind(self)
        return self

    def __exit__(self, *exc) -> None:
        self._clock._release(self)


class LockstepClock:
    """Virtual time for threaded code: one thread drives time, the others follow it, deterministically.

    For tests of a listener whose audio source paces itself on the clock while a plan runs in
    another thread. A thread made a follower (``with clock.enlist():`` entered in that thread)
    blocks in :meth:`sleep` / :meth:`wait` until the driver has moved time to its wake-up instant.
    Any other thread's ``sleep()`` *is* the driver: it moves time on, then waits until every
    follower is blocked again, so each follower ticks at each instant it asked for, as if the
    program were single-threaded. Nothing waits on the wall clock, except ``stall_s``: a follower
    stuck outside the clock that long (a deadlock, in a test) makes the driver raise.
    """

    def __init__(self, start: float = 0.0, *, stall_s: float = 30.0) -> None:
        self._now = float(start)
        self._stall_s = stall_s
        self._cond = threading.Condition()
        # follower -> (wake-up time, event) while blocked on the clock; None while running
        self._followers: dict[_Follower, tuple[float, threading.Event | None] | None] = {}
        self._threads: dict[int, _Follower] = {}

    def now(self) -> float:
        return self._now

    def enlist(self) -> _Follower:
        """A follower slot, counted from now (call in the thread that starts the follower, so the
        driver cannot run ahead before it starts); enter it in the follower's own thread."""
        follower = _Follower(self)
        with self._cond:
            self._followers[follower] = None
        return follower

    def _bind(self, follower: _Follower) -> None:
        with self._cond:
            self._threads[threading.get_ident()] = follower
            self._followers.setdefault(follower, None)

    def _release(self, follower: _Follower) -> None:
        with self._cond:
            self._threads.pop(threading.get_ident(), None)
            self._followers.pop(follower, None)
            self._cond.notify_all()

    def sleep(self, seconds: float) -> None:
        follower = self._threads.get(threading.get_ident())
        if follower is not None:
            self._block(follower, self._now + max(seconds, 0.0), None)
        elif seconds > 0:
            self.advance(seconds)

    def wait(self, event: threading.Event, seconds: float) -> bool:
        """Like MonotonicClock.wait on virtual time; a set event is seen at the driver's next step."""
        follower = self._threads.get(threading.get_ident())
        if follower is not None:
            self._block(follower, self._now + max(seconds, 0.0), event)
        elif not event.is_set() and seconds > 0:
            self.advance(seconds)
        return event.is_set()

    def advance(self, seconds: float) -> None:
        """Move time on (driver only), then wait until every follower is blocked again."""
        if seconds < 0:
            raise ValueError("a clock cannot go backwards")
        with self._cond:
            self._now += seconds
            self._cond.notify_all()
            if not self._cond.wait_for(self._followers_idle, timeout=self._stall_s):
                raise RuntimeError(f"a follower thread did not return to the LockstepClock within "
                                   f"{self._stall_s:g} s: it is blocked on something else")

    def _followers_idle(self) -> bool:
        for state in self._followers.values():
            if state is None:
                return False
            wake_at, event = state
            if wake_at <= self._now + _EPSILON_S or (event is not None and event.is_set()):
                return False
        return True

    def _block(self, follower: _Follower, wake_at: float, event: threading.Event | None) -> None:
        with self._cond:
            self._followers[follower] = (wake_at, event)
            self._cond.notify_all()  # the driver may be waiting for this follower to block
            self._cond.wait_for(lambda: self._now + _EPSILON_S >= wake_at or (event is not None and event.is_set()))
            self._followers[follower] = None

    def __repr__(self) -> str:
        return f"LockstepClock(now={self._now:.3f}, followers={len(self._followers)})"


def wall_time_iso() -> str:
    """The current UTC date and time, for records people read later (never for control)."""
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


def monotonic_from_system_ns(system_ns: int) -> float:
    """The MonotonicClock reading at the moment the system clock read ``system_ns``.

    For timestamps another component took on the wall clock (DDS stamps when a sample *arrived*),
    so the simulator can integrate from the arrival, not from when its callback got to run.
    """
    return time.monotonic() - (time.time_ns() - system_ns) / 1e9
