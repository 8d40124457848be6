"""Transcription and planning off the audio thread, so neither a 0.5-1 s decode nor a slow language
model ever delays a stop-word check.

A job transcribes an utterance (``submit``); once the listener knows the utterance is over it is
*final* and the worker goes on to plan it (``planner(transcript)``, which may ask a model). A decode
started early, at a pause, is transcribed only: a pause is often not the end, and a model must not
be asked about half a sentence. Finished work comes back through :meth:`Decoder.poll`:

- ``("transcript", key, transcript, transcribe_s, ready_at)`` for a job that was not final yet;
- ``("turn", key, turn_or_exception, transcribe_s, ready_at)`` for a planned one (``ready_at``: the
  clock time the plan was ready, from which the listener judges the command's age).

Degrading under load, without surprises:

- the queue is bounded: a new job replaces every job still waiting (only the latest utterance can
  be wanted; an older early decode is stale by construction);
- :meth:`abandon` (a stop word, or a command that grew too old) drops the work in flight: its
  result is discarded whenever it arrives, and a fresh worker takes new jobs at once, so the
  listener is ready again while an old model request runs out its deadline. At most
  ``max_abandoned`` such workers may be left finishing; past that, new jobs wait for the first of
  them to finish (``stalled`` says so, and the listener tells the person it is busy).

On a LockstepClock each worker is a follower, so decodes take no virtual time and tests stay
deterministic.
"""

from __future__ import annotations

import logging
import queue
import threading
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..audio import AudioClip
from ..errors import InputError

__all__ = ["Decoder"]

log = logging.getLogger("pupper_bt")


@dataclass
class _Job:
    key: Any
    samples: np.ndarray | None
    start: int
    final: bool
    transcript: Any = None       # given: planning only
    speech_s: float | None = None  # voice activity the listener's detector measured in it


class Decoder:
    """``submit`` / ``finalize`` / ``submit_plan`` -> (later) ``poll()``; see the module docstring.

    ``planner(transcript) -> Any`` runs on the worker thread for final jobs; ``transcript`` is the
    :class:`~pupper_bt.speech.Transcript`, or the InputError that made transcription impossible.
    """

    def __init__(self, *, pipeline: Any, planner: Callable[[Any], Any], max_abandoned: int = 2) -> None:
        self.pipeline = pipeline
        self.planner = planner
        self.clock = pipeline.robot.clock
        self.max_abandoned = max_abandoned
        self._jobs: list[_Job] = []
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._results: queue.Queue = queue.Queue()
        self._closing = False
        self._generation = 0
        self._current: threading.Thread | None = None   # the worker taking new jobs (None: stalled)
        self._busy_key: Any = None                      # the current worker's job, while it runs
        self._busy = False
        self._abandoned: list[threading.Thread] = []
        self._final: set = set()
        self._started = False

    # -- the listener's side ---------------------------------------------------------------------
    def start(self) -> None:
        with self._lock:
            if self._started:
                return
            self._started = True
            self._spawn()

    @property
    def idle(self) -> bool:
        """No job waits and the current worker is not working (abandoned work does not count)."""
        with self._lock:
            return not self._jobs and not self._busy

    @property
    def stalled(self) -> bool:
        """True when every worker is finishing abandoned work, so a new job has to wait."""
        with self._lock:
            return self._started and self._current is None

    def submitted(self, key: Any) -> bool:
        """True while the job for ``key`` is queued or being worked on by the current worker."""
        with self._lock:
            return self._busy_key == key or any(job.key == key for job in self._jobs)

    def submit(self, key: Any, samples: np.ndarray, start: int, *, final: bool = False,
               speech_s: float | None = None) -> None:
        """Transcribe ``samples`` (and plan them if ``final``), replacing any job still waiting.
        ``speech_s``: the voice activity already measured in them (the transcriber's check skips
        its own pass of the same detector)."""
        self._enqueue(_Job(key, samples, start, final, speech_s=speech_s))

    def submit_plan(self, key: Any, transcript: Any) -> None:
        """Plan an utterance whose transcript came back before it was known to be final."""
        self._enqueue(_Job(key, None, 0, True, transcript))

    def finalize(self, key: Any) -> bool:
        """``key``'s utterance is over: plan it once transcribed. False if no job for it is queued or
        running any more (its transcript, if any, is then in :meth:`poll`'s results)."""
        with self._lock:
            if self._busy_key == key or any(job.key == key for job in self._jobs):
                self._final.add(key)
                for job in self._jobs:
                    if job.key == key:
                        job.final = True
                return True
            return False

    def abandon(self) -> None:
        """Drop all work, queued and in flight; new jobs go to a free worker at once (see above)."""
        with self._lock:
            self._jobs.clear()
            self._final.clear()
            self._generation += 1
            if not self._busy:
                return  # the current worker is idle: it simply carries on, in the new generation
            if self._current is not None:
                self._abandoned.append(self._current)
            self._abandoned = [t for t in self._abandoned if t.is_alive()]
            self._current, self._busy, self._busy_key = None, False, None
            if len(self._abandoned) < self.max_abandoned + 1:
                self._spawn()
            else:
                log.warning("listen: %d abandoned requests are still finishing; the next command waits "
                            "for the first of them", len(self._abandoned))

    def poll(self) -> list[tuple]:
        out = []
        while True:
            try:
                out.append(self._results.get_nowait())
            except queue.Empty:
                return out

    def close(self) -> None:
        """Stop the current worker (abandoned ones are daemons and end with their request)."""
        self._closing = True
        self._wake.set()
        with self._lock:
            thread = self._current
        if thread is not None and thread is not threading.current_thread():
            wait = getattr(self.clock, "enlist", None)
            while thread.is_alive():
                if callable(wait):
                    self.clock.sleep(0.01)  # a LockstepClock's follower wakes only when time moves
                else:
                    thread.join(0.1)

    # -- the workers -----------------------------------------------------------------------------
    def _enqueue(self, job: _Job) -> None:
        with self._lock:
            self._jobs[:] = [job]
            if job.final:
                self._final.add(job.key)
        self._wake.set()

    def _spawn(self) -> None:
        """A new current worker (called with the lock held)."""
        enlist = getattr(self.clock, "enlist", None)
        follower = enlist() if callable(enlist) else None  # counted before it starts (LockstepClock)
        thread = threading.Thread(target=self._loop, args=(follower,), name="pupper-decode", daemon=True)
        self._current = thread
        thread.start()

    def _loop(self, follower: Any) -> None:
        if follower is not None:
            with follower:
                self._work()
        else:
            self._work()

    def _work(self) -> None:
        me = threading.current_thread()
        # On a lock-step clock the wait must go through the clock (the test driver steps it); any
        # other clock's wait would jump simulated time from this thread, so wait on the event.
        lockstep = callable(getattr(self.clock, "enlist", None))
        while not self._closing:
            with self._lock:
                if self._current is None:
                    self._current = me  # a stalled decoder: the first abandoned worker to finish takes over
                if self._current is not me:
                    return              # abandoned, and a fresh worker has the new jobs
                job = self._jobs.pop(0) if self._jobs else None
                self._busy, self._busy_key = job is not None, job.key if job else None
                generation = self._generation
                if job is None:
                    self._wake.clear()
            if job is None:
                if lockstep:
                    self.clock.wait(self._wake, 0.25)
                else:
                    self._wake.wait(0.25)
                continue
            result = self._do(job)
            with self._lock:
                if generation == self._generation and self._current is me:
                    self._results.put(result)
                    self._final.discard(job.key)
                    self._busy, self._busy_key = False, None
                else:
                    log.info("listen: dropped the late result for the utterance at %.1f s (abandoned)",
                             job.start / 16000)

    def _do(self, job: _Job) -> tuple:
        started = self.clock.now()
        transcript, transcribe_s = job.transcript, 0.0
        try:
            if transcript is None:
                clip = AudioClip(samples=job.samples, source=f"speech at {job.start / 16000:.1f} s",
                                 source_rate_hz=16000, source_channels=1)
                try:
                    transcript = self.pipeline.transcriber.transcribe(clip, speech_s=job.speech_s)
                except InputError as exc:  # unusable audio: the planner says "didn't catch that"
                    transcript = exc
                transcribe_s = self.clock.now() - started
                with self._lock:
                    final = job.final or job.key in self._final
                if not final:
                    return ("transcript", job.key, transcript, transcribe_s, self.clock.now())
            turn = self.planner(transcript)
        except Exception as exc:  # handed to the listener, which raises it on its own thread
            turn = exc
        return ("turn", job.key, turn, transcribe_s, self.clock.now())
