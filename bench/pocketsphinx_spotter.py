"""A dedicated keyword spotter, measured against the listener's Whisper stop-word decode
(bench/bench_stopwords.py): pocketsphinx 5's keyword search.

pocketsphinx (the PyPI wheel ships its US English acoustic model and CMU dictionary) scores each
window against the stop phrases alone - no language model, no transcript - and reports a phrase
whose score clears its threshold. It implements the listener's spotter contract
(``load()``, ``spot(samples, full_window=False) -> Spot``), so it could be a channel of the
listener; it is not one, because on espeak-ng speech no threshold separates the stop phrases from
ordinary speech (the README's Voice section has the figures). The phrases come from the commands
config; each gets a threshold by its number of phonemes (longer phrases score lower).
"""

from __future__ import annotations

import logging
import os
import tempfile
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from pupper_bt.clock import Clock, MonotonicClock
from pupper_bt.errors import TranscriptionError
from pupper_bt.voice.spotter import Spot, stop_phrases, stop_word_in, words_of

__all__ = ["KeywordSpotter", "kws_threshold"]

log = logging.getLogger("pupper_bt")

#: log10 of the keyword threshold for a phrase of N phonemes is BASE + PER_PHONE * N: longer
#: phrases accumulate lower scores, so they need a lower threshold (bench/bench_stopwords.py).
THRESHOLD_LOG10_BASE = 0.0
THRESHOLD_LOG10_PER_PHONE = -6.0


def kws_threshold(phones: int, *, base: float = THRESHOLD_LOG10_BASE,
                  per_phone: float = THRESHOLD_LOG10_PER_PHONE) -> float:
    """The keyword-search threshold for a phrase of ``phones`` phonemes."""
    return 10.0 ** (base + per_phone * phones)


class KeywordSpotter:
    """``spot(samples) -> Spot`` with pocketsphinx keyword search; ``load()`` builds the decoder.

    ``text`` of the Spot is the phrase found ("" if none). Not thread-safe: the listener's thread
    calls it. ``threshold_log10``: (base, per_phone), see :func:`kws_threshold`.
    """

    name = "pocketsphinx"

    def __init__(self, *, phrases: Iterable[str] | None = None, clock: Clock | None = None,
                 threshold_log10: tuple[float, float] = (THRESHOLD_LOG10_BASE, THRESHOLD_LOG10_PER_PHONE)) -> None:
        self.phrases = tuple(phrases) if phrases is not None else stop_phrases()
        self.clock = clock if clock is not None else MonotonicClock()
        self.threshold_log10 = threshold_log10
        self._decoder: Any = None
        self.keywords: dict[str, float] = {}

    def load(self) -> "KeywordSpotter":
        if self._decoder is not None:
            return self
        try:
            import pocketsphinx
        except ImportError as exc:
            raise TranscriptionError("the keyword stop-word channel needs pocketsphinx: "
                                     "pip install 'pupper_bt[voice]'") from exc
        model = Path(pocketsphinx.get_model_path())
        dictionary = model / "en-us" / "cmudict-en-us.dict"
        try:
            known = _pronunciations(dictionary, {w for p in self.phrases for w in words_of(p)})
            base, per_phone = self.threshold_log10
            for phrase in self.phrases:
                words = words_of(phrase)
                if all(w in known for w in words):
                    phones = sum(len(known[w]) for w in words)
                    self.keywords[" ".join(words)] = kws_threshold(phones, base=base, per_phone=per_phone)
                else:
                    log.info("keyword spotter: %r has a word the dictionary lacks; only Whisper listens for it",
                             phrase)
            if not self.keywords:
                raise TranscriptionError("no stop phrase is in pocketsphinx's dictionary: check the STOP "
                                         "command's phrases in the commands config")
            with tempfile.NamedTemporaryFile("w", suffix=".kws", delete=False) as handle:
                for phrase, threshold in self.keywords.items():
                    handle.write(f"{phrase} /{threshold:.0e}/\n")
                keyfile = handle.name
            try:
                config = pocketsphinx.Config(hmm=str(model / "en-us" / "en-us"), dict=str(dictionary),
                                             kws=keyfile, lm=None, loglevel="FATAL")
                self._decoder = pocketsphinx.Decoder(config)
            finally:
                os.unlink(keyfile)
        except (RuntimeError, OSError, ValueError) as exc:
            raise TranscriptionError(f"cannot start the keyword spotter ({type(exc).__name__}: {exc}): "
                                     f"reinstall pocketsphinx (pip install 'pupper_bt[voice]')") from exc
        return self

    def spot(self, samples: np.ndarray, *, full_window: bool = False) -> Spot:
        """Search ``samples`` (16 kHz mono float) for a stop phrase. ``full_window`` changes nothing
        here (the search always sees the whole window); it is part of the spotter contract."""
        self.load()
        pcm = (np.clip(np.asarray(samples, dtype=np.float32), -1.0, 1.0) * 32767).astype("<i2").tobytes()
        started = self.clock.now()
        decoder = self._decoder
        try:
            decoder.start_utt()
            decoder.process_raw(pcm, False, True)
            decoder.end_utt()
            hyp = decoder.hyp()
        except RuntimeError as exc:
            raise TranscriptionError(f"keyword stop-word check failed ({exc}): restart listening") from exc
        text = hyp.hypstr.strip() if hyp is not None else ""
        word = stop_word_in(text, phrases=self.phrases, fuzzy=False) if text else None
        return Spot(text=text, stop_word=word, no_speech_prob=0.0 if word else 1.0,
                    decode_s=self.clock.now() - started, window_s=len(samples) / 16000)


def _pronunciations(dictionary: Path, words: set[str]) -> dict[str, list[str]]:
    """The first pronunciation (list of phonemes) of each of ``words`` in a CMU dictionary file."""
    found: dict[str, list[str]] = {}
    with dictionary.open(encoding="utf-8") as handle:
        for line in handle:
            head, _, phones = line.partition(" ")
            if head in words and head not in found:
                found[head] = phones.split()
    return found

