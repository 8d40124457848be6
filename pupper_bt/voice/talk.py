"""Push-to-talk: in a noisy room an utterance is what is said between two presses of Enter."""

from __future__ import annotations

import threading

import numpy as np

from .endpoint import Utterance

__all__ = ["PushToTalk"]


class PushToTalk:
    """``press()`` from any thread (the Enter reader); ``feed(chunk, position)`` on the audio thread
    returns what the presses since the last chunk did: "talking" (a first press), or the Utterance
    said between the presses."""

    def __init__(self, *, sample_rate_hz: int = 16000) -> None:
        self.rate = sample_rate_hz
        self._lock = threading.Lock()
        self._pressed = 0
        self._talking = False
        self._audio: list[np.ndarray] = []
        self._start = 0

    def press(self) -> None:
        with self._lock:
            self._pressed += 1

    def feed(self, chunk: np.ndarray, position: int) -> list:
        with self._lock:
            presses, self._pressed = self._pressed, 0
        events: list = []
        for _ in range(presses):
            if not self._talking:
                self._talking, self._audio, self._start = True, [], position
                events.append("talking")
            else:
                self._talking = False
                samples = np.concatenate(self._audio) if self._audio else np.zeros(0, np.float32)
                events.append(Utterance(samples, self._start, self._start + len(samples), len(samples) / self.rate))
        if self._talking:
            self._audio.append(chunk)
        return events
