"""Stop signals for the entry points (``python -m pupper_bt.run`` and ``python -m pupper_bt.sim``).

Why this exists:

* A process started with ``&`` from a non-interactive shell inherits SIGINT as *ignored*, and
  Python then leaves it ignored: Ctrl+C (or ``kill -INT``) would not stop the robot. So the
  handlers for SIGINT, SIGTERM and SIGHUP are installed explicitly, whatever was inherited.
* The first signal raises KeyboardInterrupt in the main thread, which the executive turns into
  "stop the tree, stop the robot". From that moment the process is *stopping*: every further
  signal is only recorded, never raised. A second KeyboardInterrupt landing inside the cleanup
  would skip the STOP, the utterance record, or rclpy's shutdown; an rclpy/Fast DDS participant
  left running at interpreter exit is destroyed with its threads still joinable, which aborts the
  process with "terminate called without an active exception" (SIGABRT).

The library never installs handlers; only the entry points do, through :class:`StopSignals`.
"""

from __future__ import annotations

import logging
import signal
import threading
from typing import Any, Callable

__all__ = ["StopSignals", "STOP_SIGNALS", "INTERRUPTED_EXIT_CODE", "run_until_stopped"]

log = logging.getLogger("pupper_bt")

STOP_SIGNALS: tuple[signal.Signals, ...] = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
)
INTERRUPTED_EXIT_CODE = 130


class StopSignals:
    """SIGINT, SIGTERM and SIGHUP as one KeyboardInterrupt, then silence while the process stops.

    ``install()`` (from the main thread) replaces the handlers, even inherited SIG_IGN ones;
    ``begin_stopping()`` says cleanup has started (a signal from then on is recorded only; the
    first signal calls it itself); ``received`` lists every signal seen, by name; ``restore()``
    puts the previous handlers back. Usable as a context manager (install ... restore).
    """

    def __init__(self, *, signals: tuple[int, ...] = STOP_SIGNALS) -> None:
        self._signals = tuple(signals)
        self._previous: dict[int, Any] = {}
        self._stopping = False
        self.received: list[str] = []

    @property
    def stopping(self) -> bool:
        return self._stopping

    @property
    def interrupted(self) -> bool:
        """True once any stop signal arrived."""
        return bool(self.received)

    def install(self) -> "StopSignals":
        if threading.current_thread() is not threading.main_thread():
            raise RuntimeError("signal handlers can only be installed from the main thread")
        for signum in self._signals:
            if signum not in self._previous:
                self._previous[signum] = signal.signal(signum, self._handle)
        return self

    def begin_stopping(self) -> None:
        """From now on signals are recorded, not raised (call before cleanup that must finish)."""
        self._stopping = True

    def ignore(self) -> None:
        """The process is about to exit: ignore further stop signals at the kernel level.

        Python's finalization puts the default action back on every signal that has a Python
        handler (not on ignored ones), and the default action of SIGTERM, SIGHUP and SIGINT
        kills: a burst that outlasts ``main()`` would end the process by signal mid-finalization,
        while rclpy's objects are being destroyed. Work is done by then, so there is nothing left
        to record.
        """
        for signum in self._previous:
            try:
                signal.signal(signum, signal.SIG_IGN)
            except (ValueError, OSError):
                pass
        self._stopping = True

    def restore(self) -> None:
        """Put back the handlers that were there before :meth:`install` (main thread only)."""
        for signum, previous in self._previous.items():
            try:
                signal.signal(signum, previous if previous is not None else signal.SIG_DFL)
            except (ValueError, OSError, TypeError):
                pass
        self._previous.clear()

    def _handle(self, signum: int, frame: Any) -> None:
        name = _name(signum)
        self.received.append(name)
        if self._stopping:
            # Already stopping: raising here would interrupt the very cleanup that stops the robot.
            log.info("%s while stopping: recorded, the shutdown goes on", name)
            return
        self._stopping = True
        raise KeyboardInterrupt(name)

    def __enter__(self) -> "StopSignals":
        return self.install()

    def __exit__(self, *exc: Any) -> None:
        self.restore()


def run_until_stopped(body: Callable[[StopSignals], int], *, restore: bool) -> int:
    """The entry point of a long-running process: ``body(signals)`` with the stop signals
    installed; a Ctrl+C before ``body`` caught it is exit 130. ``restore`` (a caller that goes on,
    e.g. a test) puts the old handlers back; otherwise further signals are ignored, so Python's
    finalization is not killed by a late one."""
    signals = StopSignals().install()
    try:
        return body(signals)
    except KeyboardInterrupt:  # before the nodes existed
        return INTERRUPTED_EXIT_CODE
    finally:
        if restore:
            signals.restore()
        else:
            signals.ignore()


def _name(signum: int) -> str:
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"
