"""Speech to text with faster-whisper, offline by default.

The lab's voice pipeline is ``audio_path = record_audio(); text = speech_to_text(audio_path)``, then
the same parser and ``sanitize_commands()`` as typed text: speech is only ever text, never a command.

:class:`Transcriber` wraps one faster-whisper model. Building one does nothing; the model is loaded
once, on first use (or by :meth:`Transcriber.load`), because loading takes about a second and
importing faster-whisper pulls in CTranslate2 and PyAV, which the text-only CLI should never pay for.

Which model: :mod:`pupper_bt.whisper_model` (``--whisper-model``, ``$PUPPER_WHISPER_MODEL``, else the
bundled ``tiny.en``, no network needed).

Speech detection: a prompted Whisper, given noise, a tone or clicks, happily "hears" a command
("Move forward."). So before recognition a voice activity detector (Silero, shipped inside
faster-whisper) must find speech; silence is caught even earlier by a level check, without
loading anything.

Vocabulary bias: Whisper is prompted with the config's command phrasings
(:mod:`pupper_bt.speech_vocabulary`); ``vocabulary_bias=False`` turns it off; ``bench/bench_speech.py``
measures the difference.
"""

from __future__ import annotations

import functools
import logging
import math
import os
import re
import threading
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np

from .audio import MAX_DURATION_S, SAMPLE_RATE_HZ, AudioClip, load_audio, record_audio
from .clock import Clock, MonotonicClock
from .commands import CommandConfig
from .errors import TranscriptionError
from .hints import flag_hint
from .speech_vocabulary import command_phrasings, vocabulary_prompt
from .whisper_model import MODEL_ENV, load_error, resolve_model

__all__ = [
    "Transcript",
    "Transcriber",
    "speech_to_text",
    "default_transcriber",
    "record_audio",
    "vocabulary_prompt",
    "resolve_model",
    "command_phrasings",
    "MODEL_ENV",
    "MIN_CONFIDENCE",
    "MAX_NO_SPEECH_PROB",
    "MIN_SPEECH_S",
]

log = logging.getLogger("pupper_bt")

#: Below this confidence a transcript is "not understood": the CLI says "didn't catch that" and the
#: robot gets [STOP] instead of a guess. Measured with bench/bench_speech.py (espeak-ng, five
#: voices, prompt on): correct transcripts of motion commands scored 0.53 at the lowest (median
#: 0.91); with the speech check turned off, a 1 kHz tone and clicks came out as "Move forward." at
#: 0.34 and 0.32. 0.4 sits between, so the threshold is a second guard behind the speech check.
MIN_CONFIDENCE = 0.4
#: Whisper's own "this window has no speech" threshold (its default ``no_speech_threshold``).
MAX_NO_SPEECH_PROB = 0.6
#: Less speech than this, as measured by the Silero voice activity detector, is "no speech". The
#: shortest command in the spoken set ("Stop.") has about 0.4 s of it; noise, tones and clicks 0.
MIN_SPEECH_S = 0.15

# Silence added before and after the speech: Whisper hears a word that starts at the very first
# sample less reliably ("Stop." cut at both ends), and real recordings have this margin anyway.
_PAD_S = 0.5


@dataclass(frozen=True)
class Transcript:
    """What the recognizer heard, and how sure it is.

    ``confidence`` (0..1) is the token-weighted mean over segments of
    ``exp(avg_logprob) * (1 - no_speech_prob)``: the model's average per-token probability,
    discounted by its belief that there was no speech at all. ``understood`` is the gate the CLI
    uses: some words, ``confidence >= min_confidence`` and ``no_speech_prob <= max_no_speech_prob``.
    ``transcribe_s`` is the wall time recognition took (0 when the model was not needed).
    """

    text: str
    language: str
    duration_s: float
    confidence: float
    no_speech_prob: float
    avg_logprob: float | None = None
    model: str = ""
    transcribe_s: float = 0.0
    min_confidence: float = MIN_CONFIDENCE
    max_no_speech_prob: float = MAX_NO_SPEECH_PROB
    note: str = ""

    @property
    def problem(self) -> str | None:
        """Why this transcript is not understood (one phrase), or None when it is."""
        if self.note:
            return self.note
        if not re.search(r"[A-Za-z]", self.text):
            return "no words were heard"
        if self.no_speech_prob > self.max_no_speech_prob:
            return f"probably no speech (no-speech probability {self.no_speech_prob:.2f})"
        if self.confidence < self.min_confidence:
            return f"low confidence ({self.confidence:.2f} < {self.min_confidence:.2f})"
        return None

    @property
    def understood(self) -> bool:
        """True when the text is worth giving to a parser; False means "didn't catch that" -> [STOP]."""
        return self.problem is None

    @property
    def real_time_factor(self) -> float:
        """Recognition time over audio duration (below 1 is faster than real time)."""
        return self.transcribe_s / self.duration_s if self.duration_s > 0 else 0.0

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready record (for ``--json``), including ``understood`` and ``problem``."""
        data = asdict(self)
        data["understood"] = self.understood
        data["problem"] = self.problem
        for key in ("duration_s", "confidence", "no_speech_prob", "avg_logprob", "transcribe_s"):
            if isinstance(data[key], float):
                data[key] = round(data[key], 4)
        return data


class Transcriber:
    """Turns audio files into :class:`Transcript` s with one lazily loaded faster-whisper model.

    Thread-safe to load (two first calls load once). ``language="en"`` skips language detection:
    the command vocabulary is English. ``allow_download=False`` makes a model name that is not in
    the local cache fail fast instead of trying the network; ``download_root`` is where named
    models are cached (default: the Hugging Face cache).
    """

    def __init__(
        self,
        *,
        model: str | os.PathLike[str] | None = None,
        vocabulary_bias: bool = True,
        config: CommandConfig | None = None,
        device: str = "cpu",
        compute_type: str = "int8",
        cpu_threads: int | None = None,
        beam_size: int = 5,
        language: str | None = "en",
        detect_speech: bool = True,
        min_confidence: float = MIN_CONFIDENCE,
        max_no_speech_prob: float = MAX_NO_SPEECH_PROB,
        allow_download: bool = True,
        download_root: str | os.PathLike[str] | None = None,
        clock: Clock | None = None,
        prompt_prefix: str = "",
    ) -> None:
        self._model_spec = model
        self.prompt_prefix = prompt_prefix
        self.vocabulary_bias = vocabulary_bias
        self._config = config
        self.device = device
        self.compute_type = compute_type
        # CTranslate2's own default (4 threads) oversubscribes a 2-core machine and was slower there;
        # the cores this process may use (taskset), not the machine's, so a pinned run is not thrashed.
        usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
        self.cpu_threads = cpu_threads if cpu_threads is not None else min(4, usable)
        self.beam_size = beam_size
        self.language = language
        self.detect_speech = detect_speech
        self.min_confidence = min_confidence
        self.max_no_speech_prob = max_no_speech_prob
        self.allow_download = allow_download
        self.download_root = os.fspath(download_root) if download_root is not None else None
        self.clock = clock if clock is not None else MonotonicClock()
        self.model_label = ""
        self.load_s: float | None = None
        self._model: Any = None
        self._lock = threading.Lock()

    def __repr__(self) -> str:
        state = f"loaded {self.model_label}" if self._model is not None else "not loaded"
        return f"Transcriber({state}, vocabulary_bias={self.vocabulary_bias})"

    @property
    def loaded(self) -> bool:
        return self._model is not None

    @functools.cached_property
    def prompt(self) -> str:
        """The vocabulary prompt (used when ``vocabulary_bias`` is on), after ``prompt_prefix``
        (the listener's wake word: "Pupper, turn left." is heard as "Pupper", not "Popper")."""
        body = vocabulary_prompt(self._config)
        return f"{self.prompt_prefix.strip()} {body}" if self.prompt_prefix.strip() else body

    def warm_up(self) -> "Transcriber":
        """Load the model and run one throw-away decode and speech check, so the first real
        utterance is not the slow one (the first CTranslate2 decode costs several times more)."""
        self.load()
        noise = (np.random.default_rng(0).standard_normal(SAMPLE_RATE_HZ) * 0.003).astype(np.float32)
        clip = AudioClip(samples=noise, source="warm-up", source_rate_hz=SAMPLE_RATE_HZ, source_channels=1)
        if self.detect_speech:
            self._run(clip, _speech_duration_s, noise)
        self._run(clip, self._decode, noise, self.prompt if self.vocabulary_bias else None)
        return self

    def whisper_model(self) -> Any:
        """The loaded faster-whisper ``WhisperModel`` (loaded now if needed)."""
        return self.load()._model

    def second_model(self, *, cpu_threads: int = 1) -> Any:
        """Another ``WhisperModel`` of the same model, with its own CTranslate2 replica: a model
        runs one request at a time, so a decoder that must never wait for a transcription (the
        listener's stop-word spotter) needs its own. Costs one more load (~1 s, ~40 MB for tiny.en)."""
        self.load()
        target, label = resolve_model(self._model_spec)
        from faster_whisper import WhisperModel

        try:
            return WhisperModel(target, device=self.device, compute_type=self.compute_type,
                                cpu_threads=cpu_threads, local_files_only=True, download_root=self.download_root)
        except Exception as exc:  # the first load worked, so this is rare: say what to do
            raise TranscriptionError(load_error(label, target, exc)) from exc

    def load(self) -> "Transcriber":
        """Load the model now (otherwise the first :meth:`transcribe` does). Returns self."""
        if self._model is not None:
            return self
        with self._lock:
            if self._model is None:
                target, label = resolve_model(self._model_spec)
                try:
                    from faster_whisper import WhisperModel
                except ImportError as exc:
                    raise TranscriptionError(
                        "speech recognition needs faster-whisper: pip install 'pupper_bt[voice]', or type "
                        "the command" + flag_hint("--text", " with --text")
                    ) from exc
                started = self.clock.now()
                try:
                    model = WhisperModel(
                        target,
                        device=self.device,
                        compute_type=self.compute_type,
                        cpu_threads=self.cpu_threads,
                        local_files_only=not self.allow_download,
                        download_root=self.download_root,
                    )
                except Exception as exc:  # CTranslate2, huggingface_hub and OS errors alike
                    raise TranscriptionError(load_error(label, target, exc)) from exc
                self.load_s = self.clock.now() - started
                self.model_label = label
                self._model = model
                log.info("whisper model %s loaded in %.2f s", label, self.load_s)
        return self

    def transcribe(self, audio: str | os.PathLike[str] | AudioClip, *, vocabulary_bias: bool | None = None,
                   speech_s: float | None = None) -> Transcript:
        """Transcribe a file (any rate or channel count; see :func:`~pupper_bt.audio.load_audio`).

        Returns a Transcript, ``understood`` or not; raises TranscriptionError (one line, what to
        do) when the audio cannot be used or the model cannot run. Silence, and audio in which the
        voice activity detector finds no speech, return a not-understood Transcript without
        loading the model. ``speech_s``: the seconds of voice activity the caller already measured
        with the same Silero model (the listener's streaming detector), so the speech check does
        not run it a second time over the same samples (tens of ms per command, more on a Pi).
        """
        clip = audio if isinstance(audio, AudioClip) else load_audio(audio)
        if clip.duration_s > MAX_DURATION_S:  # load_audio refuses these; a hand-made clip may not
            raise TranscriptionError(
                f"audio is {clip.duration_s:.1f} s long (limit {MAX_DURATION_S:g} s): record one short command (3-5 s)"
            )
        if clip.is_silent:
            return self._empty(clip, f"the audio is silent ({clip.rms_dbfs:.0f} dBFS)")
        bias = self.vocabulary_bias if vocabulary_bias is None else vocabulary_bias
        pad = np.zeros(int(_PAD_S * SAMPLE_RATE_HZ), dtype=np.float32)
        samples = np.concatenate([pad, clip.samples, pad])
        vad_s = 0.0
        if self.detect_speech:
            started = self.clock.now()
            if speech_s is None:
                speech_s = self._run(clip, _speech_duration_s, samples)
            vad_s = self.clock.now() - started
            if speech_s < MIN_SPEECH_S:
                empty = self._empty(clip, f"no speech detected ({speech_s:.2f} s of voice activity)")
                return replace(empty, transcribe_s=vad_s)
        self.load()  # after the checks, so silence or noise never costs a model load
        started = self.clock.now()
        segments, info = self._run(clip, self._decode, samples, self.prompt if bias else None)
        elapsed_s = vad_s + (self.clock.now() - started)  # recognition time, model load excluded
        return self._summarise(segments, info, clip, elapsed_s)

    def _decode(self, samples: np.ndarray, prompt: str | None) -> tuple[list, Any]:
        segments, info = self._model.transcribe(
            samples,
            language=self.language,
            beam_size=self.beam_size,
            # One decoding pass at temperature 0: deterministic, and bounded in time (the default
            # falls back to sampling at rising temperatures, up to six passes).
            temperature=0.0,
            initial_prompt=prompt,
            condition_on_previous_text=False,
            without_timestamps=True,
        )
        return list(segments), info  # decoding happens while iterating

    @staticmethod
    def _run(clip: AudioClip, step: Any, *args: Any) -> Any:
        """Run one recognition step, translating whatever the libraries raise into one line."""
        try:
            return step(*args)
        except Exception as exc:
            raise TranscriptionError(
                f"speech recognition failed on {clip.source} ({type(exc).__name__}: {exc}): "
                f"try another recording, or type the command" + flag_hint("--text", " with --text")
            ) from exc

    def _empty(self, clip: AudioClip, note: str) -> Transcript:
        return Transcript(
            text="", language=self.language or "", duration_s=clip.duration_s, confidence=0.0,
            no_speech_prob=1.0, model=self.model_label, min_confidence=self.min_confidence,
            max_no_speech_prob=self.max_no_speech_prob, note=note,
        )

    def _summarise(self, segments: list, info: Any, clip: AudioClip, elapsed_s: float) -> Transcript:
        text = " ".join(s.text.strip() for s in segments if s.text.strip())
        weights = [max(len(getattr(s, "tokens", ()) or ()), 1) for s in segments]
        total = sum(weights)
        if total and segments:
            avg_logprob = sum(w * s.avg_logprob for w, s in zip(weights, segments)) / total
            no_speech = sum(w * s.no_speech_prob for w, s in zip(weights, segments)) / total
            confidence = sum(
                w * math.exp(min(s.avg_logprob, 0.0)) * (1.0 - s.no_speech_prob)
                for w, s in zip(weights, segments)
            ) / total
        else:
            avg_logprob, no_speech, confidence = None, 1.0, 0.0
        transcript = Transcript(
            text=text,
            language=getattr(info, "language", None) or self.language or "",
            duration_s=clip.duration_s,
            confidence=min(max(confidence, 0.0), 1.0),
            no_speech_prob=min(max(no_speech, 0.0), 1.0),
            avg_logprob=avg_logprob,
            model=self.model_label,
            transcribe_s=elapsed_s,
            min_confidence=self.min_confidence,
            max_no_speech_prob=self.max_no_speech_prob,
        )
        log.info("heard %r (confidence %.2f, %s) in %.2f s", text, transcript.confidence,
                 "understood" if transcript.understood else transcript.problem, elapsed_s)
        return transcript


def _speech_duration_s(samples: np.ndarray) -> float:
    """Seconds of voice activity in 16 kHz ``samples`` (Silero VAD, model cached by faster-whisper)."""
    from faster_whisper.vad import VadOptions, get_speech_timestamps

    # No padding around detected speech: this measures speech, it does not cut audio.
    options = VadOptions(min_speech_duration_ms=0, min_silence_duration_ms=100, speech_pad_ms=0)
    spans = get_speech_timestamps(samples, options, sampling_rate=SAMPLE_RATE_HZ)
    return sum(span["end"] - span["start"] for span in spans) / SAMPLE_RATE_HZ


@functools.lru_cache(maxsize=1)
def default_transcriber() -> Transcriber:
    """The process-wide Transcriber behind :func:`speech_to_text` (model and env as at first call)."""
    return Transcriber()


def speech_to_text(audio_path: str | os.PathLike[str]) -> str:
    """The lab's ``speech_to_text(audio_path)``: the transcribed text, or ``""`` if nothing was understood.

    An empty string makes every parser answer STOP, so a mumble never becomes motion. Raises
    TranscriptionError for unusable audio. Use :class:`Transcriber` for the confidence.
    """
    transcript = default_transcriber().transcribe(audio_path)
    return transcript.text if transcript.understood else ""
