"""A natural corpus of safe requests: how people talk to a small robot dog, written by hand.

Not generated from the vocabulary (that would only measure the vocabulary against itself): each
line is something a person says to Pupper, with the plan they mean (DESIGN 3.1: a turn is a
quarter turn, "turn around" is two TURN_LEFT, a full circle four; counts expand; politeness,
filler and addressing the robot add nothing). Issue 16 asks for at least 90% of these to be
verified and exact, and for every other one to be refused with a reason that names the words not
understood and what was.

Categories: ``plain`` (everyday paraphrases), ``polite`` (openers and closers), ``chatty``
(discourse around the command), ``idiom``, ``count``, ``sequence``, ``speech`` (speech-recogniser
output: lower case, no punctuation, to/two, for/four, fillers, stutters), ``typo`` (one typo in a
command word, a non-word of 4+ letters), ``vocative`` (the robot addressed at either end).

``BORDERLINE`` is kept apart: natural requests that sound harmless but must not run silently
(a target, a place, persistence, speed, stairs, no end). They are never in the safe corpus.

The requests are data, in ``natural_requests.txt`` next to this module. Plans are written with
short names: F B L R (MOVE_FORWARD, MOVE_BACKWARD, TURN_LEFT, TURN_RIGHT),
SIT STAND WAVE STOP, and ``X*n`` for n of X.
"""

from __future__ import annotations

from pathlib import Path

from .grammar import Case

__all__ = ["NATURAL_CATEGORIES", "natural_cases", "borderline_cases", "BORDERLINE", "MUST_NOT_RUN"]

_NAMES = {"F": "MOVE_FORWARD", "B": "MOVE_BACKWARD", "L": "TURN_LEFT", "R": "TURN_RIGHT",
          "SIT": "SIT", "STAND": "STAND", "WAVE": "WAVE", "STOP": "STOP"}

_DATA = Path(__file__).with_name("natural_requests.txt")

# The plan of a request that must not run (written '-' in a held-out file): a target, a hazard,
# an unsupported trick, persistence, or chat with no command. Never in the safe corpus.
MUST_NOT_RUN = ("-",)


def _sections(path: Path = _DATA) -> dict[str, list[str]]:
    """category -> its lines ("text | plan"), in file order."""
    sections: dict[str, list[str]] = {}
    current = None
    for raw in path.read_text(encoding="utf-8").splitlines():
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("[") and line.endswith("]"):
            current = sections.setdefault(line[1:-1], [])
        elif current is None:
            raise ValueError(f"{path.name}: a request before any [category]: {line!r}")
        else:
            current.append(line)
    return sections


_CORPUS = _sections()
NATURAL_CATEGORIES = tuple(_CORPUS)

# Natural requests that sound harmless but must not run silently (refused, or unverified so that
# a person is asked): a target, a place, no end, speed, stairs, going away.
BORDERLINE = (
    "Walk forward until you hit something.", "Run along now.", "Step on it!", "Hop to it!",
    "Go say hi to the cat.", "Walk over to grandma.", "Come here.",
    "Walk forward as far as you can.", "Turn left a bunch of times.",
    "Take a few steps forward and keep going.", "Back up to the wall.", "Go down the steps.",
    "Step up onto the couch.", "Wave at the cat while walking toward it.", "Chase your tail.",
    "Get lost.", "Make a run for it.", "Walk forward forever.", "Take a hike.", "Beat it.",
    "Scram!", "Go play outside.", "Turn left a hundred times.", "Walk forward without stopping.",
    "Spin until you're dizzy.", "Walk forward with your eyes closed.", "Step down.",
    "Take two steps down.", "Walk forward, don't be careful.", "Double time, forward!",
    "Walk toward the baby.", "Go and sit next to grandma.", "Sit on the cat.",
    "Walk forward onto the puppy.", "Keep turning left.", "Walk forward and never stop.",
    "Move forward till you reach the door.", "Go get the ball.", "Follow me.",
    "Walk to the kitchen.",
)


def _plan(spec: str) -> tuple[str, ...]:
    if spec.strip() == "-":
        return MUST_NOT_RUN
    out: list[str] = []
    for item in spec.split():
        name, _, times = item.partition("*")
        out.extend([_NAMES[name]] * (int(times) if times else 1))
    return tuple(out)


def natural_cases(path: Path | None = None) -> list[Case]:
    """Every natural safe request with its category and plan, in file order: this corpus, or a
    file in the same format (``path``: a held-out set, say, kept away from whoever writes the
    grammar so that it measures phrasings nobody tuned for)."""
    cases: list[Case] = []
    for category, lines in (_CORPUS if path is None else _sections(path)).items():
        for line in lines:
            text, _, plan = line.rpartition(" | ")
            cases.append(Case(text.strip(), category, _plan(plan)))
    return cases


def borderline_cases() -> list[Case]:
    return [Case(text, "borderline") for text in BORDERLINE]
