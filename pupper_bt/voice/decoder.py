"""Full transcriptions off the audio thread, so a 0.5-1 s decode never delays a stop-word check.

One worker thread takes jobs (``submit(key, samples, start)``) and leaves finished turns in
``results``; the listener collects them between chunks. On a LockstepClock the worker is a
follower, so each decode takes no virtual time and the tests stay deterministic.
"""

from __future__ import annotations

import logging
import queue
import threading
from typing import Any

import numpy as np

from ..audio import AudioClip

__all__ = ["Decoder"]

log = logging.getLogger("pupper_bt")


class Decoder:
    """``submit`` -> (later) ``poll()`` returns ``(key, turn, decode_s)`` tuples (``pipeline.plan_audio``)."""

    def __init__(self, *, pipeline: Any) -> None:
        self.pipeline = pipeline
        self.clock = pipeline.robot.clock
        self._jobs: list[tuple[Any, np.ndarray, int]] = []
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._results: queue.Queue = queue.Queue()
        self._closing = False
        self._busy = False
        self._inflight: set = set()
        self._thread: threading.Thread | None = None

    def start(self) -> None:
        if self._thread is not None:
            return
        enlist = getattr(self.clock, "enlist", None)
        follower = enlist() if callable(enlist) else None
        self._thread = threading.Thread(target=self._loop, args=(follower,), name="pupper-decode", daemon=True)
        self._thread.start()

    @property
    def idle(self) -> bool:
        with self._lock:
            return not self._jobs and not self._busy

    def submitted(self, key: Any) -> bool:
        """True while the job for ``key`` is queued or being decoded."""
        with self._lock:
            return key in self._inflight

    def submit(self, key: Any, samples: np.ndarray, start: int) -> None:
        with self._lock:
            self._jobs.append((key, samples, start))
            self._inflight.add(key)
        self._wake.set()

    def poll(self) -> list[tuple[Any, Any, float]]:
        out = []
        while True:
            try:
                out.append(self._results.get_nowait())
            except queue.Empty:
                return out

    def close(self) -> None:
        self._closing = True
        self._wake.set()
        thread = self._thread
        if thread is not None and thread is not threading.current_thread():
            wait = getattr(self.clock, "enlist", None)
            while thread.is_alive():
                if callable(wait):
                    self.clock.sleep(0.01)  # a LockstepClock's follower wakes only when time moves
                else:
                    thread.join(0.1)

    def _loop(self, follower: Any) -> None:
        if follower is not None:
            with follower:
                self._work()
        else:
            self._work()

    def _work(self) -> None:
        wait = getattr(self.clock, "wait", None)
        while not self._closing:
            with self._lock:
                job = self._jobs.pop(0) if self._jobs else None
                self._busy = job is not None
                if job is None:
                    self._wake.clear()
            if job is None:
                if callable(wait):
                    wait(self._wake, 0.25)
                else:
                    self._wake.wait(0.25)
                continue
            key, samples, start = job
            started = self.clock.now()
            try:
                clip = AudioClip(samples=samples, source=f"speech at {start / 16000:.1f} s",
                                 source_rate_hz=16000, source_channels=1)
                turn = self.pipeline.plan_audio(clip)
            except Exception as exc:  # handed to the listener, which records it
                turn = exc
            with self._lock:
                self._results.put((key, turn, self.clock.now() - started))
                self._inflight.discard(key)
                self._busy = False
