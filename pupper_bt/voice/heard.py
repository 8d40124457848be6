"""What a command's transcript becomes: a plan, or the reason it is not one (not understood, no
wake word). Runs on the decoder's thread, because planning may ask a language model."""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from typing import Any

from .spotter import words_of

__all__ = ["Planned", "Skip", "plan_transcript", "strip_wake_word"]


@dataclass(frozen=True)
class Skip:
    """A transcript that does not become a plan: the text heard, why (for the record), the status line."""

    text: str
    reason: str
    line: str
    transcript: Any = None


@dataclass(frozen=True)
class Planned:
    """The pipeline's turn for a transcript, and how long planning took (a model may take seconds)."""

    turn: Any
    plan_s: float
    note: str = ""   # a status line to show first (the plan was refused)


def strip_wake_word(text: str, wake_word: str, *, similarity: float = 0.8) -> str | None:
    """``text`` after its leading wake word ("Pupper, turn left" -> "turn left"), or None if it
    does not start with it. A near miss of the recogniser ("Popper") counts (``similarity``, 0..1):
    what follows must still be a complete command, so this can only ever make speech *ignored*."""
    wake = words_of(wake_word)
    said = words_of(text)
    if not wake or len(said) < len(wake):
        return None
    head = " ".join(said[: len(wake)])
    if head != " ".join(wake) and difflib.SequenceMatcher(None, head, " ".join(wake)).ratio() < similarity:
        return None
    # Drop the same number of words from the original text, keeping its punctuation for the parser.
    rest = text
    for _ in wake:
        match = re.search(r"[A-Za-z]+(?:'[A-Za-z]+)?", rest)
        rest = rest[match.end():] if match else ""
    return rest.lstrip(" ,.!?;:-")


def plan_transcript(transcript: Any, *, pipeline: Any, wake_word: str | None, similarity: float = 0.8,
                    allow_unverified: bool = False) -> Skip | Planned:
    """``transcript`` (or the InputError that stopped transcription) -> Skip or Planned.

    Not understood is a Skip, not a STOP plan: between plans the robot is still, and a mumble must
    not count as a command. With ``wake_word``, only what follows it is planned. A plan that needs
    confirmation is refused unless ``allow_unverified``: nobody is asked in listen mode."""
    if isinstance(transcript, Exception) or not transcript.understood:
        why = getattr(transcript, "problem", None) or str(transcript) or "no speech"
        heard = getattr(transcript, "text", "")
        return Skip(heard, f"didn't catch that ({why})", f"didn't catch that ({why}); listening",
                    None if isinstance(transcript, Exception) else transcript)
    text = transcript.text
    if wake_word:
        rest = strip_wake_word(text, wake_word, similarity=similarity)
        if rest is None:
            return Skip(text, f"does not start with the wake word {wake_word!r}",
                        f'ignored "{text}" (no wake word "{wake_word}")', transcript)
        if not words_of(rest):
            return Skip(text, "only the wake word: say the command after it",
                        f'heard "{text}": say the command after "{wake_word}"', transcript)
        text = rest
    clock = pipeline.robot.clock
    started = clock.now()
    turn = pipeline.plan_text(text, input="audio", transcript=transcript)
    plan_s = clock.now() - started
    if getattr(turn, "needs_confirmation", False) and not allow_unverified:
        turn = pipeline.permit(turn)  # the one gate's refusal, hints and all: nobody is asked here
        if turn.plan.refused:
            return Planned(turn, plan_s, f"refused: {turn.plan.reason}")
    return Planned(turn, plan_s)
