"""The vocabulary bias: Whisper's "previous text" prompt, built from the commands config.

Whisper continues from a prompt. Giving it the robot's command phrasings ("Stand up. Sit down.
Move forward. ...") makes the tiny model hear "turn left and sit" instead of "turn
left and hit". Which phrasings:
the config's, never a list restated here. Each enabled command contributes its spoken name
("move forward" for MOVE_FORWARD), unless one of its ``phrases`` already starts with it ("sit down"
for SIT), then its ``phrases`` (not a motion's: see :func:`command_phrasings`); so a config that
adds LIE_DOWN with ``phrases: ["lie down"]`` adds "Lie down." to the prompt. ``bench/bench_speech.py`` measures the prompt against none.
"""

from __future__ import annotations

from .commands import Command, CommandConfig, load_config

__all__ = ["command_phrasings", "vocabulary_prompt", "JOINED_EXAMPLE", "PROMPT_ORDER"]

#: One joined request, so the model expects commands chained with "and" ("turn left and sit", not
#: "turn left and hit"): the two commands' spoken names, placed after the third command's
#: phrasings. The tiny model is sensitive to the prompt's layout; this one was the best of those
#: measured on the lab's examples and on a held-out set of other phrasings (bench/bench_speech.py).
JOINED_EXAMPLE = ((Command.TURN_LEFT, Command.SIT), Command.TURN_RIGHT)
#: The built-ins first in this order (postures first measured best, as for the joined example);
#: commands a config adds follow, in the config's order. A layout, not vocabulary.
PROMPT_ORDER = (Command.STAND, Command.SIT, Command.MOVE_FORWARD, Command.MOVE_BACKWARD, Command.TURN_LEFT,
                Command.TURN_RIGHT, Command.WAVE, Command.STOP)


def command_phrasings(config: CommandConfig | None = None) -> dict[Command, tuple[str, ...]]:
    """What the prompt says for each enabled command, lower case: its spoken name unless a phrase
    of the config extends it, then the config's ``phrases`` (``SIT`` -> ("sit down",)); a motion
    (``kind: "motion"``) says only its spoken name: motions take counts, and with a motion's other
    phrase as a sentence of the prompt ("Walk forward.") tiny.en cut the count off ("walk forward
    four steps" heard as "Walk forward. Four steps.", which plans five steps) in 6 of 7 voices."""
    config = config if config is not None else load_config()
    enabled = list(config.enabled)
    ordered = [c for c in PROMPT_ORDER if c in enabled] + [c for c in enabled if c not in PROMPT_ORDER]
    out: dict[Command, tuple[str, ...]] = {}
    for command in ordered:
        name, spec = command.spoken, config.spec(command)
        phrases = [] if spec.kind == "motion" else [" ".join(p.lower().split()) for p in spec.phrases]
        extends = any(p == name or p.startswith(name + " ") for p in phrases)
        out[command] = tuple(dict.fromkeys(([] if extends else [name]) + phrases))
    return out


def vocabulary_prompt(config: CommandConfig | None = None) -> str:
    """The decoding prompt: every phrasing of every enabled command as a sentence, with the joined
    example after TURN_RIGHT's (``"Stand up. Get on your feet. Sit down. Move forward. ..."``).

    Measured on espeak-ng speech of the lab's examples, other phrasings and "walk forward four/two
    steps" in 7 voices (98 clips, the rule parser judging): this layout 86/98, every lab example
    right, as the former fixed list (86/98); with the motions' phrases too 82/98
    (counts cut off, see :func:`command_phrasings`); the config's other phrases as one comma list
    80/98 ("Walk forward, four steps."); one sentence per command without them 75/98 ("Say hello"
    misheard in most voices). The price of leaving "walk forward" out:
    tiny.en hears "walk" as "work" in en-gb, en-029 and en-gb-x-rp, which the parser refuses."""
    (first, second), after = JOINED_EXAMPLE
    said = command_phrasings(config)
    phrases: list[str] = []
    for command, phrasings in said.items():
        phrases.extend(phrasings)
        if command is after and first in said and second in said:
            phrases.append(f"{first.spoken} and {second.spoken}")
    return " ".join(f"{p[:1].upper()}{p[1:]}." for p in phrases)
