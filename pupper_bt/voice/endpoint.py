"""Endpointing: where an utterance starts and ends in a stream of voice-activity decisions.

Pure logic on (chunk, speech probability) pairs, so it is tested without a model. Hysteresis keeps a
word's quiet consonants inside it: speech starts at probability >= ``start_threshold`` and goes on
while it stays >= ``stop_threshold``. An utterance ends after ``end_silence_s`` below that (the
person stopped talking); a shorter ``pause_s`` gap asks for a stop-word check, so a spoken "stop" is
looked at about 0.1 s after it ends, not 0.4 s, and a ``decode_after_s`` gap (0.2 s) is a
:class:`Pause`, where the listener starts the full decode early. Long speech also asks for a check every
``spot_every_s``, so a "stop" said into continuous talk is still heard.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Endpointer", "Pause", "SpeechStarted", "SpotRequest", "Utterance", "END_SILENCE_S", "DECODE_AFTER_S"]

#: How long a silence ends an utterance. Short enough to answer promptly, long enough for the pause
#: between "turn left" and "and sit" (espeak-ng leaves ~0.15 s; people about 0.2-0.3 s).
END_SILENCE_S = 0.4
#: How long a silence starts an early full decode (kept if nothing more is said): longer than the
#: gaps between words (espeak-ng ~0.15 s), so a sentence is not decoded once per word - under load
#: each wasted decode delayed the real one by a whole decode - and shorter than END_SILENCE_S.
DECODE_AFTER_S = 0.2


@dataclass(frozen=True)
class SpeechStarted:
    start: int  # first sample of the utterance (after the pre-roll)


@dataclass(frozen=True)
class SpotRequest:
    """Look for a stop word in ``samples`` (the latest part of the utterance, ending at ``end``)."""

    samples: np.ndarray
    start: int
    end: int
    utterance_start: int
    voiced_end: int = 0                     # where the speech heard so far ended
    utterance: np.ndarray | None = None     # the whole utterance so far (for an early full decode)
    at_pause: bool = False                  # asked for by a pause (not by long speech)


@dataclass(frozen=True)
class Pause:
    """The speaker paused ``decode_after_s``: ``samples`` is the utterance so far (from ``start``),
    its speech ending at ``voiced_end``; worth decoding now, in case it is the end."""

    samples: np.ndarray
    start: int
    voiced_end: int
    speech_s: float = 0.0  # voice activity so far, as Utterance.speech_s


@dataclass(frozen=True)
class Utterance:
    """One utterance: ``samples`` from ``start`` (pre-roll included) to ``end`` (the last voiced
    chunk's end, trailing silence excluded), as sample indexes into the stream."""

    samples: np.ndarray
    start: int
    end: int
    speech_s: float
    cut: bool = False  # ended by max_utterance_s rather than by silence

    @property
    def duration_s(self) -> float:
        return len(self.samples) / 16000.0


class Endpointer:
    """Feed ``push(chunk, probability)`` for every chunk; it returns the events that chunk caused."""

    def __init__(
        self,
        *,
        sample_rate_hz: int = 16000,
        chunk_frames: int = 512,
        start_threshold: float = 0.5,
        stop_threshold: float = 0.35,
        end_silence_s: float = END_SILENCE_S,
        pause_s: float = 0.1,
        decode_after_s: float = DECODE_AFTER_S,
        preroll_s: float = 0.3,
        min_speech_s: float = 0.1,
        max_utterance_s: float = 15.0,
        spot_every_s: float = 0.5,
        spot_window_s: float = 1.5,
        tail_s: float = 0.15,
    ) -> None:
        self.rate = sample_rate_hz
        self.chunk = chunk_frames
        self.start_threshold = start_threshold
        self.stop_threshold = stop_threshold
        chunks = lambda s: max(1, int(round(s * sample_rate_hz / chunk_frames)))  # noqa: E731
        self._end_chunks = chunks(end_silence_s)
        self._pause_chunks = chunks(pause_s)
        self._decode_chunks = chunks(decode_after_s)
        self._preroll = int(preroll_s * sample_rate_hz)
        self._min_speech_chunks = chunks(min_speech_s)
        self._max_samples = int(max_utterance_s * sample_rate_hz)
        self._spot_every = int(spot_every_s * sample_rate_hz)
        self._spot_window = int(spot_window_s * sample_rate_hz)
        self._tail = int(tail_s * sample_rate_hz)
        self._position = 0                       # samples pushed so far
        self._history: list[np.ndarray] = []     # recent chunks, for the pre-roll
        self._buffer: list[np.ndarray] | None = None  # the utterance being heard, or None
        self._start = 0
        self._last_voiced_end = 0
        self._silent_chunks = 0
        self._voiced_chunks = 0
        self._last_spot_end = 0

    @property
    def in_speech(self) -> bool:
        return self._buffer is not None

    @property
    def last_voiced_end(self) -> int:
        """The sample index where the latest voiced chunk ended."""
        return self._last_voiced_end

    @property
    def position(self) -> int:
        return self._position

    def push(self, chunk: np.ndarray, probability: float) -> list:
        events: list = []
        begin = self._position
        self._position += len(chunk)
        voiced_to_start = probability >= self.start_threshold
        voiced = probability >= self.stop_threshold
        if self._buffer is None:
            self._history.append(chunk)
            keep = -(-self._preroll // self.chunk) + 1  # whole chunks covering the pre-roll, + this one
            del self._history[:-keep]
            if not voiced_to_start:
                return events
            pre = np.concatenate(self._history[:-1]) if len(self._history) > 1 else np.zeros(0, np.float32)
            pre = pre[-self._preroll:] if self._preroll else pre[:0]
            self._buffer = [pre, chunk]
            self._start = begin - len(pre)
            self._last_voiced_end = self._position
            self._silent_chunks = 0
            self._voiced_chunks = 1
            self._last_spot_end = self._start
            self._history = []
            events.append(SpeechStarted(self._start))
            return events
        self._buffer.append(chunk)
        if voiced:
            self._silent_chunks = 0
            self._voiced_chunks += 1
            self._last_voiced_end = self._position
            if self._position - self._last_spot_end >= self._spot_every:
                events.append(self._spot_request())
        else:
            self._silent_chunks += 1
            if self._silent_chunks == self._pause_chunks and self._voiced_chunks >= self._min_speech_chunks:
                events.append(self._spot_request(at_pause=True))
            if self._silent_chunks == self._decode_chunks < self._end_chunks \
                    and self._voiced_chunks >= self._min_speech_chunks:
                samples = self._samples()
                events.append(Pause(samples[: self._last_voiced_end - self._start + self._tail], self._start,
                                    self._last_voiced_end, self._voiced_chunks * self.chunk / self.rate))
        if self._silent_chunks >= self._end_chunks:
            events.append(self._finish(cut=False))
        elif self._position - self._start >= self._max_samples:
            events.append(self._finish(cut=True))
        return events

    def _samples(self) -> np.ndarray:
        return np.concatenate(self._buffer) if self._buffer else np.zeros(0, np.float32)

    def _spot_request(self, *, at_pause: bool = False) -> SpotRequest:
        samples = self._samples()
        start = max(self._start, self._position - self._spot_window)
        self._last_spot_end = self._position
        return SpotRequest(samples[start - self._start:], start, self._position, self._start,
                           self._last_voiced_end, samples, at_pause)

    def _finish(self, *, cut: bool):
        samples = self._samples()
        end = self._position if cut else min(self._position, self._last_voiced_end + self._tail)
        speech_s = self._voiced_chunks * self.chunk / self.rate
        enough = self._voiced_chunks >= self._min_speech_chunks
        start = self._start
        self._buffer = None
        self._history = []
        if not enough:
            return _Discarded(start, end)
        return Utterance(samples[: end - start], start, self._last_voiced_end, speech_s, cut)


@dataclass(frozen=True)
class _Discarded:
    """A blip of voice activity too short to be a word (a click, a cough): not an utterance."""

    start: int
    end: int
