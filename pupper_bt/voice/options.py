"""What a listener may be told: the wake word, push-to-talk, and how long a command may take to decide.

Kept apart from the loop (:mod:`.listener`) because the CLI, the lab's voice flow and the benches
build these without needing the loop's machinery.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["ListenOptions", "MAX_COMMAND_AGE_S"]

#: The oldest a spoken command may be when its plan is ready (end of the utterance -> plan ready).
#: Commands started 0.8 s after speech at idle, 1.4-3.1 s at load 5-7 (issue 20), and a decode took
#: ~5 s at load 10 on 2 cores; a slow model may answer after 30 s (--llm-timeout). 5 s keeps the
#: loaded cases and refuses the late answer; the status line says "busy" after 1 s meanwhile.
#: On a slower machine raise it with --max-command-age.
MAX_COMMAND_AGE_S = 5.0


@dataclass(frozen=True)
class ListenOptions:
    """``wake_word``: utterances must start with it (stop words excepted); ``push_to_talk``: an
    utterance is what is said between two presses of Enter (``toggle()``); ``allow_unverified``:
    run plans that need confirmation instead of refusing them; ``max_command_age_s``: see
    :data:`MAX_COMMAND_AGE_S`; ``busy_note_after_s``: after this long deciding a command the status
    line says so (the person knows they were heard, and that "stop" still works)."""

    wake_word: str | None = None
    push_to_talk: bool = False
    allow_unverified: bool = False
    wake_similarity: float = 0.8
    max_command_age_s: float = MAX_COMMAND_AGE_S
    busy_note_after_s: float = 1.0
