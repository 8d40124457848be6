"""A plan running in its own thread, so the listener keeps hearing while the robot moves.

The listener's thread does the audio (voice activity, stop-word checks, decoding); this thread runs
``Pipeline.execute`` (the executive's tick loop). Neither waits for the other: a decode of 50 ms
never delays a tick, and a spoken stop reaches ``KarelPupper.request_stop()``, which wakes the tick
loop at once. Stopping is repeated by :meth:`PlanRunner.keep_stopping` until the run is over, so a
stop that lands before the executive's first tick is not lost.
"""

from __future__ import annotations

import logging
import threading
from typing import Any

import py_trees
from py_trees.common import Status

from ..behaviours import CommandAction

__all__ = ["PlanRunner"]

log = logging.getLogger("pupper_bt")


class PlanRunner:
    """Runs one turn at a time: ``start(turn, root)``, then ``running`` / ``progress`` / ``result``."""

    def __init__(self, *, pipeline: Any) -> None:
        self.pipeline = pipeline
        self._thread: threading.Thread | None = None
        self._root: py_trees.behaviour.Behaviour | None = None
        self._stop = threading.Event()
        self.turn: Any = None
        self.result: Any = None
        self.error: BaseException | None = None

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def start(self, turn: Any, root: py_trees.behaviour.Behaviour) -> None:
        if self.running:
            raise RuntimeError("a plan is already running")
        self._stop.clear()
        self.turn, self.result, self.error, self._root = turn, None, None, root
        clock = self.pipeline.robot.clock
        # A LockstepClock (tests) must count this thread before it starts, or time runs ahead of it.
        enlist = getattr(clock, "enlist", None)
        follower = enlist() if callable(enlist) else None
        self._thread = threading.Thread(target=self._run, args=(turn, root, follower),
                                        name="pupper-plan", daemon=True)
        self._thread.start()

    def _run(self, turn: Any, root: Any, follower: Any) -> None:
        try:
            if follower is not None:
                with follower:
                    self.result = self.pipeline.execute(turn, root=root)
            else:
                self.result = self.pipeline.execute(turn, root=root)
        except BaseException as exc:  # reported on the listener's thread (the record is already kept)
            self.error = exc
            log.warning("the plan ended with %s: %s", type(exc).__name__, exc)

    def request_stop(self) -> None:
        """Pre-empt the running plan (repeated by keep_stopping until it is over)."""
        self._stop.set()
        self.pipeline.robot.request_stop()

    def keep_stopping(self) -> None:
        """Called on every chunk: repeats a stop request while the plan is still running."""
        if self._stop.is_set() and self.running:
            self.pipeline.robot.request_stop()

    def join(self, timeout_s: float | None = None) -> None:
        if self._thread is not None:
            self._thread.join(timeout_s)

    def progress(self) -> tuple[str, int, int] | None:
        """(command, its number, how many) of the action running now, or None (read for display)."""
        root = self._root
        if root is None or not self.running:
            return None
        actions = sorted((b for b in root.iterate() if isinstance(b, CommandAction)), key=lambda a: a.index)
        for number, action in enumerate(actions, 1):
            if action.status == Status.RUNNING:
                return action.command.value, number, len(actions)
        return None
