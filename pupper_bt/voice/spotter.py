"""The stop-word spotter: is there a "stop" in the last second or so of speech?

Chosen by measurement (bench/bench_listen.py, DESIGN notes in the README's Voice section): the same
Whisper model as the commands, but with the encoder run on the window's own length instead of a 30 s
window. CTranslate2 accepts shorter inputs; for a 1-2 s window that cuts one decode from about
0.55 s to 20-60 ms on this machine's 2 cores, which is what makes a spoken stop land within a few
hundred milliseconds. The price is that a short-context Whisper tends to repeat what it heard
("Stop. Stop. Stop."), which does not matter for spotting one word, and that it is less accurate
than a full decode, which is why commands still get the full decode (speech.Transcriber).

The decode is prompted with the stop words, greedy (beam 1) and capped at a few tokens. A window
counts as a stop when one of its words is a stop word (:func:`stop_word_in`; the phrases come from
the commands config, :func:`stop_phrases`). A false stop costs a
stop, never a motion, so the match is deliberately generous: any word, anywhere in the window.
"""

from __future__ import annotations

import logging
import re
from dataclasses import dataclass
from typing import Any, Iterable

import numpy as np

from ..clock import Clock, MonotonicClock
from ..commands import Command, CommandConfig, load_config
from ..hints import flag_hint

__all__ = ["StopWordSpotter", "Spot", "stop_phrases", "stop_word_in", "words_of", "whisper_prompt"]

log = logging.getLogger("pupper_bt")

#: What the decoding prompt ends on, after the stop phrases: the robot addressed with a command.
#: Measured on espeak-ng: with "Pupper stop." in it, or with the stop words last, the pause after
#: the wake word in "Pupper, turn left" decoded as "Pupper stop" / "Stop it." and ate the command;
#: ending on "Pupper, sit down." it decodes as "Bop it" and every stop word was still heard.
PROMPT_TAIL = "Pupper, sit down."


def stop_phrases(config: CommandConfig | None = None) -> tuple[str, ...]:
    """What stops the robot whenever it is heard: the STOP command's name and its ``phrases`` in
    the commands config ("stop", "halt", "freeze", "wait", "hold still", "hold on"), lower case."""
    config = config if config is not None else load_config()
    said = [Command.STOP.value.lower(), *(p.lower() for p in config.spec(Command.STOP).phrases)]
    return tuple(dict.fromkeys(" ".join(words_of(p)) for p in said if words_of(p)))


def whisper_prompt(phrases: Iterable[str]) -> str:
    """The short decode's prompt: the stop phrases as sentences, then :data:`PROMPT_TAIL`."""
    return " ".join(f"{p[:1].upper()}{p[1:]}." for p in phrases) + " " + PROMPT_TAIL


def words_of(text: str) -> list[str]:
    """Lower-case words, punctuation dropped ("Stop! Pupper, stop." -> stop, pupper, stop)."""
    return re.findall(r"[a-z]+(?:'[a-z]+)?", text.lower())


def _within_one_edit(a: str, b: str) -> bool:
    if abs(len(a) - len(b)) > 1:
        return False
    if len(a) == len(b):
        return sum(x != y for x, y in zip(a, b)) <= 1
    short, long_ = (a, b) if len(a) < len(b) else (b, a)
    return any(long_[:i] + long_[i + 1:] == short for i in range(len(long_)))


def _inflected(word: str, base: str) -> bool:
    """"stops", "stopped", "stopping", "freezes", "halted" are their base word."""
    if not word.startswith(base[:-1]) or len(word) <= len(base):
        return False
    stems = {base, base + base[-1]} | ({base[:-1]} if base.endswith("e") else set())
    return any(word == stem + end for stem in stems for end in ("s", "es", "ed", "d", "ing"))


def stop_word_in(text: str, *, phrases: Iterable[str] | None = None, fuzzy: bool = True) -> str | None:
    """The first stop word in ``text``, as the first word of its phrase ("hold" for "hold on"), or None.

    ``phrases`` default to :func:`stop_phrases` of the default config. Each phrase counts by its
    first word alone, inflected or not: a short decode hears many a "halt" as "Hold.", and people
    say "hold it". ``fuzzy``: a word one letter away from a stop word of 4+ letters counts too
    ("Palt", "top" in "But there's top" for "Pupper stop"): how the short decode mishears them,
    measured on espeak-ng voices. It can only add stops, and a false stop is never worse than a stop.
    """
    firsts = tuple(dict.fromkeys(words_of(p)[0] for p in (phrases if phrases is not None else stop_phrases())
                                 if words_of(p)))
    for word in words_of(text):
        base = next((w for w in firsts if word == w or _inflected(word, w)), None)
        if base is None and fuzzy and len(word) >= 3:
            base = next((w for w in firsts if len(w) >= 4 and _within_one_edit(word, w)), None)
        if base is not None:
            return base
    return None


@dataclass(frozen=True)
class Spot:
    """One look at a window: what the short decode heard, and the stop word in it (or None)."""

    text: str
    stop_word: str | None
    no_speech_prob: float
    decode_s: float
    window_s: float

    @property
    def first_sentence(self) -> str:
        """The heard text without the repetitions a short-context decode adds."""
        head = re.split(r"(?<=[.!?])\s", self.text.strip(), maxsplit=1)[0]
        return head.strip()


class StopWordSpotter:
    """``spot(samples) -> Spot`` on 16 kHz mono audio, using ``transcriber``'s Whisper model.

    ``transcriber`` is a :class:`~pupper_bt.speech.Transcriber`. ``own_model``: load a second copy
    of its model for the spotter (the listener does): a CTranslate2 model runs one request at a
    time, so with a shared one a stop word waited for the whole transcription of the command being
    decided (seconds under load). Not thread-safe: the listener's thread calls it.
    """

    name = "whisper"

    def __init__(self, *, transcriber: Any, clock: Clock | None = None,
                 phrases: Iterable[str] | None = None, max_no_speech_prob: float = 0.6,
                 max_new_tokens: int = 8, min_window_s: float = 2.0, own_model: bool = False) -> None:
        self.transcriber = transcriber
        self.own_model = own_model
        self._model: Any = None
        self.clock = clock if clock is not None else MonotonicClock()
        self.phrases = tuple(phrases) if phrases is not None else stop_phrases()
        self.max_no_speech_prob = max_no_speech_prob
        self.max_new_tokens = max_new_tokens
        self.min_window_s = min_window_s
        self._prompt_ids: list[int] | None = None

    def _whisper(self) -> Any:
        if self._model is None:
            self._model = self.transcriber.second_model() if self.own_model else self.transcriber.whisper_model()
        return self._model

    def load(self) -> "StopWordSpotter":
        model = self._whisper()
        if self._prompt_ids is None:
            from faster_whisper.tokenizer import Tokenizer

            tokenizer = Tokenizer(model.hf_tokenizer, model.model.is_multilingual, task="transcribe",
                                  language="en")
            self._tokenizer = tokenizer
            self._prompt_ids = ([tokenizer.sot_prev] + tokenizer.encode(" " + whisper_prompt(self.phrases))
                                + list(tokenizer.sot_sequence) + [tokenizer.no_timestamps])
        return self

    def spot(self, samples: np.ndarray, *, full_window: bool = False) -> Spot:
        """Decode ``samples`` and look for a stop word. ``full_window``: encode a whole 30 s window,
        as Whisper was trained (about 0.55 s instead of 20-60 ms, and more accurate): the listener's
        second look at an utterance that ended during a run without a stop word in it."""
        import ctranslate2

        from ..errors import TranscriptionError

        self.load()
        model = self._whisper()
        samples = np.asarray(samples, dtype=np.float32)
        rate = 16000
        # Silence around the window: at least min_window_s in all, so a lone "stop" has context.
        lead = np.zeros(int(0.1 * rate), dtype=np.float32)
        need = max(0, int(self.min_window_s * rate) - len(samples) - len(lead))
        audio = np.concatenate([lead, samples, np.zeros(need + int(0.1 * rate), dtype=np.float32)])
        started = self.clock.now()
        try:
            features = model.feature_extractor(audio)
            frames = features.shape[-1] - (features.shape[-1] % 2)  # the encoder halves the frames
            features = features[:, :frames]
            if full_window:
                features = np.pad(features[:, :3000], ((0, 0), (0, max(0, 3000 - frames))))
            features = np.ascontiguousarray(features[None], dtype=np.float32)
            encoded = model.model.encode(ctranslate2.StorageView.from_array(features), to_cpu=False)
            prompt = self._prompt_ids
            result = model.model.generate(encoded, [prompt], beam_size=1,
                                          max_length=len(prompt) + self.max_new_tokens,
                                          return_no_speech_prob=True, suppress_blank=True)[0]
        except Exception as exc:  # CTranslate2 errors: one line, what to do
            hint = flag_hint("--text", ", or use --text")
            raise TranscriptionError(f"stop-word check failed ({type(exc).__name__}: {exc}): "
                                     f"restart listening{hint}") from exc
        ids = [i for i in result.sequences_ids[0] if i < self._tokenizer.eot]
        text = self._tokenizer.decode(ids).strip()
        no_speech = float(getattr(result, "no_speech_prob", 0.0))
        word = stop_word_in(text, phrases=self.phrases) if no_speech <= self.max_no_speech_prob else None
        spot = Spot(text=text, stop_word=word, no_speech_prob=no_speech,
                    decode_s=self.clock.now() - started, window_s=len(samples) / rate)
        log.debug("spotter heard %r (no-speech %.2f) in %.0f ms%s", text, no_speech, spot.decode_s * 1000,
                  f": STOP WORD {word!r}" if word else "")
        return spot
