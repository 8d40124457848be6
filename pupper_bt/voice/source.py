"""Where live audio comes from: the :class:`AudioSource` seam.

A source hands out 16 kHz mono float32 chunks of ``chunk_frames`` samples, in order, as they arrive.
``read()`` blocks until the next chunk is there and returns None when the stream has ended (a file
played out, or :meth:`close` called). ``time_of(sample)`` says when a sample was heard, on the
listener's clock, so every latency is measured from the moment the person stopped speaking.

- :class:`MicrophoneSource`: sounddevice's InputStream; its callback queues chunks (it never blocks
  the audio thread), at the device's own rate if it cannot do 16 kHz (resampled here).
- :class:`WavStreamSource`: a recording streamed *as if spoken now*: chunk k is released when the
  clock reaches ``start + (k + 1) * chunk_s``. On the wall clock that is real time (for WSL users
  without a microphone, and for the benchmark); on a :class:`~pupper_bt.clock.LockstepClock` it is
  virtual time (the tests).
"""

from __future__ import annotations

import logging
import math
import queue
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from ..audio import SAMPLE_RATE_HZ, _brief, _read_wav, _WAV_MAGIC, to_mono_16k
from ..clock import Clock
from ..errors import TranscriptionError

__all__ = ["AudioSource", "MicrophoneSource", "WavStreamSource", "CHUNK_FRAMES", "MAX_STREAM_S"]

log = logging.getLogger("pupper_bt")

#: 32 ms: the window Silero VAD takes at 16 kHz, so one chunk is one voice-activity decision.
CHUNK_FRAMES = 512
#: A WAV to stream may be a long session, not one command; an hour is still far from memory limits.
MAX_STREAM_S = 3600.0


@runtime_checkable
class AudioSource(Protocol):
    """Live audio, chunk by chunk. Constructing one opens nothing; :meth:`start` does."""

    sample_rate_hz: int
    chunk_frames: int

    def start(self) -> None:
        """Open the device or file and start the stream's timeline (raise TranscriptionError if not)."""
        ...

    def read(self) -> np.ndarray | None:
        """The next chunk (float32, ``chunk_frames`` long), blocking until it arrives; None at the end."""
        ...

    def time_of(self, sample_index: int) -> float:
        """The clock time at which sample ``sample_index`` of the stream was heard."""
        ...

    def close(self) -> None:
        """Stop the stream; a blocked :meth:`read` returns None. Safe to call twice."""
        ...


class WavStreamSource:
    """A recording played into the listener in real time on ``clock`` (see the module docstring).

    Any file :func:`~pupper_bt.audio.load_audio` reads is accepted, up to ``MAX_STREAM_S``; the last
    chunk is padded with silence. ``lead_s`` / ``tail_s`` add silence before and after, so speech at
    the file's very start is heard whole and the last utterance is endpointed.
    """

    def __init__(self, path: str | Path, *, clock: Clock, chunk_frames: int = CHUNK_FRAMES,
                 lead_s: float = 0.0, tail_s: float = 1.0) -> None:
        self.path = Path(path)
        self.clock = clock
        self.chunk_frames = chunk_frames
        self.sample_rate_hz = SAMPLE_RATE_HZ
        self.lead_s = lead_s
        self.tail_s = tail_s
        self._samples: np.ndarray | None = None
        self._next = 0
        self._started_at: float | None = None
        self._closed = False

    @classmethod
    def from_samples(cls, samples: np.ndarray, *, clock: Clock, name: str = "<samples>",
                     **options: Any) -> "WavStreamSource":
        """A source over 16 kHz mono samples already in memory (tests and the benchmark)."""
        source = cls(name, clock=clock, **options)
        source._samples = np.asarray(samples, dtype=np.float32)
        return source

    @property
    def duration_s(self) -> float:
        return 0.0 if self._samples is None else len(self._samples) / self.sample_rate_hz

    def load(self) -> "WavStreamSource":
        """Read and check the file now (a bad file fails before any model is loaded)."""
        if self._samples is None:
            self._samples = _load_stream(self.path)
        return self

    def start(self) -> None:
        self.load()
        lead = np.zeros(int(self.lead_s * self.sample_rate_hz), dtype=np.float32)
        tail = np.zeros(int(self.tail_s * self.sample_rate_hz), dtype=np.float32)
        samples = np.concatenate([lead, self._samples, tail])
        samples = np.pad(samples, (0, -len(samples) % self.chunk_frames))
        self._samples = samples.astype(np.float32)
        self.lead_s = self.tail_s = 0.0  # applied once, even if started again
        self._next = 0
        self._started_at = self.clock.now()

    def read(self) -> np.ndarray | None:
        if self._started_at is None:
            self.start()
        assert self._samples is not None
        if self._closed or self._next >= len(self._samples):
            return None
        end = self._next + self.chunk_frames
        due = self._started_at + end / self.sample_rate_hz
        wait_s = due - self.clock.now()
        if wait_s > 0:
            self.clock.sleep(wait_s)  # the last sample of this chunk has now been "spoken"
        chunk = self._samples[self._next:end]
        self._next = end
        return chunk

    def time_of(self, sample_index: int) -> float:
        return (self._started_at or 0.0) + sample_index / self.sample_rate_hz

    def close(self) -> None:
        self._closed = True

    def __repr__(self) -> str:
        return f"WavStreamSource({str(self.path)!r})"


def _load_stream(path: Path) -> np.ndarray:
    """A whole recording as 16 kHz mono, with load_audio's checks but a session-length limit."""
    from ..audio import load_audio

    try:
        with path.open("rb") as handle:
            magic = handle.read(4)
    except OSError:
        magic = b""  # load_audio says what is wrong with the path
    if magic not in _WAV_MAGIC:
        return load_audio(path, max_duration_s=MAX_STREAM_S).samples
    data, rate_hz = _read_wav(path)
    if data.ndim == 0 or data.shape[0] == 0:
        raise TranscriptionError(f"audio file {path} contains no audio samples (header only): record again")
    if data.shape[0] / max(rate_hz, 1) > MAX_STREAM_S:
        raise TranscriptionError(f"audio file {path} is longer than {MAX_STREAM_S / 60:g} minutes: "
                                 f"stream a shorter recording")
    if np.issubdtype(data.dtype, np.floating) and not np.all(np.isfinite(data)):
        raise TranscriptionError(f"audio file {path} contains invalid samples (NaN or infinity): record again")
    return to_mono_16k(data, rate_hz)


class MicrophoneSource:
    """The default (or ``device``) input, 16 kHz mono, through sounddevice's InputStream.

    The PortAudio callback only copies the block into a queue; ``read()`` takes chunks from it on the
    listener's thread. Blocks that arrive while the listener is busy (decoding) wait in the queue,
    so no audio is lost, only heard late. ``sounddevice_module`` stands in for the package in tests.
    """

    def __init__(self, *, clock: Clock, device: int | str | None = None,
                 chunk_frames: int = CHUNK_FRAMES, sounddevice_module: Any = None) -> None:
        self.clock = clock
        self.device = device
        self.chunk_frames = chunk_frames
        self.sample_rate_hz = SAMPLE_RATE_HZ
        self._sd = sounddevice_module
        self._stream: Any = None
        self._queue: queue.Queue = queue.Queue()
        self._pending = np.zeros(0, dtype=np.float32)
        self._device_rate_hz = SAMPLE_RATE_HZ
        self._first_at: float | None = None
        self._delivered = 0
        self._closed = False

    def start(self) -> None:
        from ..audio import _import_sounddevice

        sd = self._sd if self._sd is not None else _import_sounddevice()
        errors = tuple({getattr(sd, "PortAudioError", OSError), OSError, ValueError, RuntimeError})
        try:
            info = sd.query_devices(self.device, kind="input")
        except errors as exc:
            raise TranscriptionError(f"no microphone found ({_brief(exc)}): connect one, or stream a "
                                     f"recording with --audio-stream FILE.wav") from exc
        rate_hz = SAMPLE_RATE_HZ
        try:
            sd.check_input_settings(device=self.device, channels=1, dtype="float32", samplerate=rate_hz)
        except errors:
            rate_hz = int(float(info["default_samplerate"]))
            log.info("microphone cannot record at %d Hz; listening at %d Hz", SAMPLE_RATE_HZ, rate_hz)
        self._device_rate_hz = rate_hz
        blocksize = int(math.ceil(self.chunk_frames * rate_hz / SAMPLE_RATE_HZ))

        def callback(indata, frames, time_info, status) -> None:  # PortAudio's thread: copy, no more
            if status:
                log.debug("microphone: %s", status)
            self._queue.put(np.array(indata[:, 0], dtype=np.float32))

        try:
            self._stream = sd.InputStream(samplerate=rate_hz, channels=1, dtype="float32",
                                          blocksize=blocksize, device=self.device, callback=callback)
            self._stream.start()
        except errors as exc:
            raise TranscriptionError(f"cannot listen to the microphone ({_brief(exc)}): check it, or "
                                     f"stream a recording with --audio-stream FILE.wav") from exc
        log.info("listening on %s at %d Hz", info.get("name", "the default input"), rate_hz)

    def read(self) -> np.ndarray | None:
        if self._closed:
            return None
        while len(self._pending) < self.chunk_frames:
            if self._closed:
                return None
            try:
                block = self._queue.get(timeout=0.5)
            except queue.Empty:
                continue
            if block is None:
                return None
            if self._first_at is None:
                self._first_at = self.clock.now() - len(block) / self._device_rate_hz
            if self._device_rate_hz != SAMPLE_RATE_HZ:
                block = to_mono_16k(block, self._device_rate_hz)
            self._pending = np.concatenate([self._pending, block])
        chunk, self._pending = self._pending[:self.chunk_frames], self._pending[self.chunk_frames:]
        self._delivered += len(chunk)
        return chunk

    def time_of(self, sample_index: int) -> float:
        return (self._first_at or self.clock.now()) + sample_index / SAMPLE_RATE_HZ

    def close(self) -> None:
        self._closed = True
        self._queue.put(None)
        stream, self._stream = self._stream, None
        if stream is not None:
            try:
                stream.stop()
                stream.close()
            except Exception:  # closing a device that vanished must not mask why we are closing
                log.debug("closing the microphone failed", exc_info=True)
