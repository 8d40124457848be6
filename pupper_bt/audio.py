"""Audio in: loading and checking files, and recording from the microphone.

Everything a person can hand the voice pipeline (a recording from the microphone, a ``.wav`` made on
another computer, a file that is empty, cut short, the wrong rate or not audio at all) passes through
:func:`load_audio`. It either returns a clean :class:`AudioClip` (16 kHz mono float32, what Whisper
expects) or raises :class:`~pupper_bt.errors.TranscriptionError` with one line saying what to do.
No model is touched here, so every bad-input case is cheap to detect and to test.

WAV (PCM 8/16/24/32-bit or float, any rate, any channel count) is read with scipy. Other formats
(flac, ogg, mp3, m4a, ...) are decoded with PyAV, which faster-whisper already depends on.
"""

from __future__ import annotations

import logging
import math
import os
import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .errors import TranscriptionError
from .hints import flag_hint

__all__ = [
    "AudioClip",
    "load_audio",
    "to_mono_16k",
    "write_wav",
    "record_audio",
    "DEFAULT_RECORD_S",
    "SAMPLE_RATE_HZ",
    "MAX_DURATION_S",
    "MIN_DURATION_S",
    "SILENCE_RMS_DBFS",
]

log = logging.getLogger("pupper_bt")

#: Whisper models are trained on 16 kHz mono; everything is converted to this.
SAMPLE_RATE_HZ = 16_000
#: One Whisper window. A spoken command takes seconds; longer audio is refused rather than cut,
#: because cutting could drop a "stop" or a "don't" at the end.
MAX_DURATION_S = 30.0
#: Shorter than this cannot hold a word (a single syllable takes about 0.15 s).
MIN_DURATION_S = 0.1
#: RMS level below which a clip is treated as silence without running the model. -60 dBFS is far
#: below speech at any sane microphone gain (about -40 to -10 dBFS) and above a muted input's
#: dither. Whisper, given digital silence, sometimes invents "Thank you." - this gate prevents it.
SILENCE_RMS_DBFS = -60.0

_WAV_MAGIC = (b"RIFF", b"RIFX", b"RF64")
#: 30 s of 8-channel 48 kHz float64 is about 92 MB; anything far bigger is not a spoken command, and
#: is refused before it is read into memory.
_MAX_FILE_BYTES = 128 * 1024 * 1024


@dataclass(frozen=True)
class AudioClip:
    """Audio ready for recognition: ``samples`` are float32 in [-1, 1], mono, ``SAMPLE_RATE_HZ``.

    ``source_rate_hz`` and ``source_channels`` record what the file was, for reports.
    """

    samples: np.ndarray
    source: str
    source_rate_hz: int
    source_channels: int
    sample_rate_hz: int = SAMPLE_RATE_HZ

    @property
    def duration_s(self) -> float:
        return len(self.samples) / self.sample_rate_hz

    @property
    def rms_dbfs(self) -> float:
        """Loudness in dB relative to full scale; ``-inf`` for all-zero audio."""
        if len(self.samples) == 0:
            return -math.inf
        rms = float(np.sqrt(np.mean(np.square(self.samples, dtype=np.float64))))
        return 20.0 * math.log10(rms) if rms > 0 else -math.inf

    @property
    def is_silent(self) -> bool:
        """True when the clip is too quiet to contain speech (see ``SILENCE_RMS_DBFS``)."""
        return self.rms_dbfs < SILENCE_RMS_DBFS


def _brief(exc: BaseException, limit: int = 80) -> str:
    """A library's message cut to one short line, for inside our own."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _to_float(data: np.ndarray) -> np.ndarray:
    """Integer PCM to float32 in [-1, 1]; float data passes through."""
    if data.dtype == np.uint8:  # 8-bit WAV is unsigned, centred on 128
        return (data.astype(np.float32) - 128.0) / 128.0
    if np.issubdtype(data.dtype, np.integer):
        return data.astype(np.float32) / float(-np.iinfo(data.dtype).min)
    return data.astype(np.float32)


def to_mono_16k(data: np.ndarray, rate_hz: int) -> np.ndarray:
    """Any PCM array (frames, or frames x channels) at ``rate_hz`` -> float32 mono at 16 kHz.

    Channels are averaged (a stereo recording of one speaker is the same voice twice). Resampling
    uses a polyphase filter (scipy), which band-limits properly: 48 kHz input does not alias.
    """
    samples = _to_float(np.asarray(data))
    if samples.ndim == 2:
        samples = samples.mean(axis=1, dtype=np.float32)
    elif samples.ndim != 1:
        raise TranscriptionError(f"audio has an unexpected shape {samples.shape}: use a mono or stereo WAV")
    if rate_hz != SAMPLE_RATE_HZ and len(samples):
        from scipy.signal import resample_poly

        g = math.gcd(int(rate_hz), SAMPLE_RATE_HZ)
        samples = resample_poly(samples, SAMPLE_RATE_HZ // g, int(rate_hz) // g).astype(np.float32)
    return np.ascontiguousarray(np.clip(samples, -1.0, 1.0), dtype=np.float32)


def _read_wav(path: Path) -> tuple[np.ndarray, int]:
    try:
        from scipy.io import wavfile
    except ImportError as exc:  # scipy comes with the voice extra
        raise TranscriptionError(
            "reading WAV files needs scipy: pip install 'pupper_bt[voice]'"
        ) from exc
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            rate_hz, data = wavfile.read(str(path))
        except Exception as exc:  # scipy fails in many ways on malformed files (even UnboundLocalError)
            raise TranscriptionError(
                f"audio file {path} is not a readable WAV ({_brief(exc)}): record it again or convert it to "
                f"16-bit PCM WAV (sox IN.wav -b 16 OUT.wav)"
            ) from exc
    for warning in caught:
        # A truncated file (recording interrupted) still holds usable audio: use it, but say so.
        log.warning("audio file %s: %s", path, warning.message)
    return data, int(rate_hz)


def _read_other(path: Path) -> tuple[np.ndarray, int]:
    try:
        from faster_whisper.audio import decode_audio
    except ImportError as exc:
        raise TranscriptionError(
            f"audio file {path} is not a WAV file: convert it to WAV (16 kHz mono) or "
            f"pip install 'pupper_bt[voice]' to read other formats"
        ) from exc
    try:
        return decode_audio(str(path), sampling_rate=SAMPLE_RATE_HZ), SAMPLE_RATE_HZ
    except Exception as exc:  # PyAV raises its own FFmpegError family for anything undecodable
        raise TranscriptionError(
            f"audio file {path} is neither WAV nor another audio format that can be decoded "
            f"({type(exc).__name__}): record again or pass a 16 kHz mono WAV"
        ) from exc


def load_audio(
    path: str | Path,
    *,
    max_duration_s: float = MAX_DURATION_S,
    min_duration_s: float = MIN_DURATION_S,
) -> AudioClip:
    """Read ``path`` and return it as 16 kHz mono float32, or raise TranscriptionError.

    Refused, each with its own message: a missing file, a directory, an empty (0-byte) file, a
    file that is not audio, a WAV with a header and no samples, audio shorter than
    ``min_duration_s`` or longer than ``max_duration_s`` (checked before resampling, so a long
    file costs nothing), and audio containing NaN or infinity. Silence and noise are *not*
    errors: they are valid audio in which nobody said anything, which recognition reports as
    "not understood".
    """
    path = Path(path)
    try:
        if not path.exists():
            raise TranscriptionError(f"audio file {path} not found: check the " + flag_hint("--audio", "--audio path", "path"))
        if path.is_dir():
            raise TranscriptionError(f"{path} is a directory, not an audio file: pass a .wav file")
        size = path.stat().st_size
        with path.open("rb") as handle:
            magic = handle.read(4)
    except PermissionError as exc:
        raise TranscriptionError(f"audio file {path} cannot be read (permission denied): check its permissions") from exc
    except OSError as exc:
        raise TranscriptionError(f"audio file {path} cannot be read ({exc.strerror or exc}): pass another file") from exc
    if size == 0:
        raise TranscriptionError(f"audio file {path} is empty (0 bytes): record again" + flag_hint("--record", " (--record 4)") + " or pass another file")

    if size > _MAX_FILE_BYTES:
        raise TranscriptionError(
            f"audio file {path} is {size / 2**20:.0f} MB, far longer than one command: "
            f"record one short command (3-5 s)"
        )
    data, rate_hz = _read_wav(path) if magic in _WAV_MAGIC else _read_other(path)
    channels = 1 if data.ndim == 1 else int(data.shape[1])
    frames = int(data.shape[0])
    if rate_hz <= 0:
        raise TranscriptionError(f"audio file {path} declares a sample rate of {rate_hz} Hz: the file is corrupt, record again")
    if frames == 0 or channels == 0:
        raise TranscriptionError(f"audio file {path} contains no audio samples (header only): record again")
    duration_s = frames / rate_hz
    if duration_s > max_duration_s:
        raise TranscriptionError(
            f"audio file {path} is {duration_s:.1f} s long (limit {max_duration_s:g} s): "
            f"record one short command (3-5 s)"
        )
    if duration_s < min_duration_s:
        raise TranscriptionError(
            f"audio file {path} is only {duration_s * 1000:.0f} ms long: too short for a command, record 3-5 s"
        )
    if np.issubdtype(data.dtype, np.floating) and not np.all(np.isfinite(data)):
        raise TranscriptionError(f"audio file {path} contains invalid samples (NaN or infinity): record again")
    samples = to_mono_16k(data, rate_hz)
    return AudioClip(samples=samples, source=str(path), source_rate_hz=rate_hz, source_channels=channels)


def write_wav(path: str | Path, samples: np.ndarray, *, sample_rate_hz: int = SAMPLE_RATE_HZ) -> Path:
    """Write mono or multi-channel audio as 16-bit PCM WAV (the most portable kind) and return the path.

    Float input is taken to be in [-1, 1]; int16 is written as is.
    """
    import wave

    path = Path(path)
    data = np.asarray(samples)
    if np.issubdtype(data.dtype, np.floating):
        data = np.round(np.clip(data, -1.0, 1.0) * 32767.0).astype("<i2")
    elif data.dtype != np.int16:
        raise ValueError(f"write_wav needs float or int16 samples, not {data.dtype}")
    channels = 1 if data.ndim == 1 else int(data.shape[1])
    with wave.open(str(path), "wb") as out:
        out.setnchannels(channels)
        out.setsampwidth(2)
        out.setframerate(int(sample_rate_hz))
        out.writeframes(data.astype("<i2").tobytes())
    return path


#: The lab recommends 3-5 s for one command; 4 s leaves room to start speaking.
DEFAULT_RECORD_S = 4.0
MIN_RECORD_S = 1.0
MAX_RECORD_S = MAX_DURATION_S


def _import_sounddevice() -> Any:
    try:
        import sounddevice
    except ImportError as exc:
        raise TranscriptionError(
            "recording needs the sounddevice package: pip install 'pupper_bt[voice]', "
            "or record a WAV elsewhere and pass it" + flag_hint("--audio", " with --audio FILE.wav")
        ) from exc
    except OSError as exc:  # sounddevice raises OSError when the PortAudio library is missing
        raise TranscriptionError(
            "recording needs the PortAudio library (sudo apt install libportaudio2), "
            "or record a WAV elsewhere and pass it" + flag_hint("--audio", " with --audio FILE.wav")
        ) from exc
    return sounddevice


def record_audio(
    seconds: float = DEFAULT_RECORD_S,
    *,
    path: str | Path | None = None,
    sample_rate_hz: int = SAMPLE_RATE_HZ,
    device: int | str | None = None,
    sounddevice_module: Any = None,
) -> Path:
    """Record ``seconds`` (1 to 30) from the microphone into a 16-bit mono WAV and return its path.

    Blocks while recording (this runs before any tree exists, never inside a tick). ``path``
    defaults to a new temporary ``pupper_*.wav`` that the caller owns. If the device cannot
    record at ``sample_rate_hz`` its default rate is used; :func:`load_audio` resamples later.
    ``sounddevice_module`` replaces the ``sounddevice`` package (the seam tests use to stand in
    for the sound card; everything after the device is real). No PortAudio, no microphone or a
    failed recording -> TranscriptionError suggesting ``--audio FILE.wav``.
    """
    try:
        seconds = float(seconds)
    except (TypeError, ValueError) as exc:
        raise TranscriptionError(f"record length must be a number of seconds, not {seconds!r}: use 4" + flag_hint("--record", " (--record 4)")) from exc
    if not (MIN_RECORD_S <= seconds <= MAX_RECORD_S):  # also false for NaN
        raise TranscriptionError(
            f"record length must be {MIN_RECORD_S:g} to {MAX_RECORD_S:g} seconds, not {seconds:g}: "
            f"3-5 s fits one command" + flag_hint("--record", " (--record 4)")
        )
    sd = sounddevice_module if sounddevice_module is not None else _import_sounddevice()
    device_errors = tuple(
        {getattr(sd, "PortAudioError", OSError), OSError, ValueError, RuntimeError}
    )
    try:
        info = sd.query_devices(device, kind="input")
    except device_errors as exc:
        raise TranscriptionError(
            f"no microphone found ({_brief(exc)}): connect one, or record a WAV elsewhere and pass it"
            + flag_hint("--audio", " with --audio FILE.wav")
        ) from exc
    rate_hz = int(sample_rate_hz)
    try:
        sd.check_input_settings(device=device, channels=1, dtype="int16", samplerate=rate_hz)
    except device_errors:
        rate_hz = int(float(info["default_samplerate"]))
        log.info("microphone cannot record at %d Hz; recording at its %d Hz", sample_rate_hz, rate_hz)
    frames = int(round(seconds * rate_hz))
    log.info("recording %.1f s at %d Hz from %s", seconds, rate_hz, info.get("name", "the default input"))
    try:
        data = sd.rec(frames, samplerate=rate_hz, channels=1, dtype="int16", device=device)
        sd.wait()
    except device_errors as exc:
        raise TranscriptionError(
            f"recording from the microphone failed ({_brief(exc)}): check it, or pass a recording"
            + flag_hint("--audio", " (--audio FILE.wav)")
        ) from exc
    except BaseException:
        sd.stop()  # Ctrl+C while recording: release the device before the interrupt propagates
        raise
    samples = np.asarray(data, dtype=np.int16).reshape(frames, -1)[:, 0]
    if path is None:
        handle, name = tempfile.mkstemp(prefix="pupper_", suffix=".wav")
        os.close(handle)
        path = Path(name)
    return write_wav(path, samples, sample_rate_hz=rate_hz)
