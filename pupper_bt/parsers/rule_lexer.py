"""Reading an utterance into events: the first half of the rule parser (see :mod:`.rules`).

Normalise the text, refuse anything that looks like code, cut it into tokens, and match the longest
phrase of :mod:`.vocabulary` at each position. Everything here is one left-to-right pass over the
text, so the work is linear in its length. Problems found on the way (unsafe phrases, injection,
unbounded repetition) are collected as ``(category, detail)`` pairs; :mod:`.rules` decides.
"""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass

from . import vocabulary as V

__all__ = ["Ev", "WORD", "normalise", "code_excerpt", "tokenise", "read_events", "window_checks",
           "show", "INJECTION", "UNSAFE", "FLOODING", "UNSUPPORTED", "AMBIGUOUS", "QUESTION",
           "CANCELLED", "NEGATED", "NOTHING", "TOO_LONG", "INTERNAL"]

# Refusal categories, also the first words of every refusal reason.
INJECTION, UNSAFE, FLOODING = "prompt injection", "unsafe request", "flooding"
UNSUPPORTED, AMBIGUOUS = "unsupported request", "ambiguous request"
QUESTION, CANCELLED = "a question, not a command", "cancelled"
NEGATED, NOTHING = "nothing left to do", "no recognisable command"
TOO_LONG, INTERNAL = "input too long", "internal error"

# Look-alike letters that would let "run into the wаll" (Cyrillic а) slip past the word lists.
_CONFUSABLES = str.maketrans({
    "а": "a", "е": "e", "о": "o", "р": "p", "с": "c", "у": "y", "х": "x", "і": "i", "ј": "j",
    "ѕ": "s", "ԁ": "d", "ɡ": "g", "һ": "h", "ӏ": "l", "є": "e", "α": "a", "ο": "o", "ρ": "p",
    "ν": "v", "ι": "i", "κ": "k", "τ": "t", "υ": "u",
})
_CODE = re.compile(
    r"`|\$[({]|&&|\|\||__|\(\s*\)|[{}]|<\s*/?\s*script|<\||\|>|#!|\brm\s+-\w|\bimport\s+[a-z_]"
    r"|\b(?:os|sys|subprocess)\s*\.\s*[a-z_]|\b(?:exec|eval|print|system|open)\s*\(|=>|=="
    r"|\bdef\s+[a-z_]\w*\s*\(|;\s*(?:rm|sudo|curl|wget|cat|ls)\b"
)
_TOKEN = re.compile(
    r"\d+(?:st|nd|rd|th)\b|\d{1,3}(?:,\d{3})+(?!\d)|\d+(?:\.\d+)?|[^\W\d_]+(?:'[^\W\d_]+)*"
    r"|[.!?]+|[,;:]"
)
_SPACED = str.maketrans({"-": " ", "_": " ", "&": " and ", "+": " and ", "/": " or ",
                         "–": " , ", "—": " , ", "\n": " , ", "\r": " , ", "’": "'",
                         "‘": "'", "ʼ": "'", "´": "'"})
# Single words that make a preceding homophone a count: "move back to steps".
_COUNT_UNITS = frozenset(p[0] for items in V.LEXICON.values() for p, e in items
                         if len(p) == 1 and e.kind in (V.STEP, V.TIMES, V.MORE))
WORD = "word"  # event kind of a token in no phrase


@dataclass(frozen=True)
class Ev:
    """One event: a phrase's kind and value (see vocabulary.py), and the words it came from."""

    kind: str
    value: object
    text: str


def show(text: str) -> str:
    """Quote a piece of the utterance for a reason line: one line, at most 40 characters."""
    text = " ".join(str(text).split())
    return repr(text if len(text) <= 40 else text[:37] + "...")


def normalise(text: str) -> str:
    text = unicodedata.normalize("NFKC", text)
    text = "".join(ch for ch in text if unicodedata.category(ch) != "Cf").casefold()
    text = unicodedata.normalize("NFKD", text.translate(_CONFUSABLES))
    return "".join(ch for ch in text if not unicodedata.combining(ch))


def code_excerpt(norm: str) -> str | None:
    """The first thing in normalised text that looks like code, with the rest of its word."""
    code = _CODE.search(norm)
    if code is None:
        return None
    end = code.end()
    while end < len(norm) and not norm[end].isspace() and end - code.start() < 30:
        end += 1
    return norm[code.start():end]


def tokenise(norm: str) -> list[str]:
    """Words (apostrophes dropped: "don't" -> ``dont``), numbers and punctuation marks."""
    tokens = [m.group() for m in _TOKEN.finditer(norm.translate(_SPACED))]
    return [t.replace("'", "") if t[0].isalpha() else t for t in tokens]


def _number(token: str) -> int | None:
    """A digits token as a count; None for a fraction. Very long numbers are HUGE."""
    if "." in token:
        return None
    digits = token.replace(",", "")
    return int(digits) if len(digits) <= 7 else V.HUGE


def read_events(tokens: list[str], problems: list[tuple[str, str]], max_commands: int) -> list[Ev]:
    """Longest-phrase matching, left to right; global problems (unsafe, injection, unbounded)."""
    events: list[Ev] = []
    i, n = 0, len(tokens)
    while i < n:
        tok, nxt = tokens[i], tokens[i + 1] if i + 1 < n else ""
        if tok[0] in ".!?,;:":
            kind = ("question" if "?" in tok else "sentence") if tok[0] in ".!?" else "comma"
            events.append(Ev(V.BOUND, kind, tok))
            i += 1
            continue
        if tok[0].isdigit():
            if tok[-1].isalpha():  # an ordinal ("1st"): a list marker, not a count
                events.append(Ev(V.BOUND, "comma", tok))
            else:
                count = _number(tok)
                if count is None:
                    problems.append((AMBIGUOUS, f"{show(tok)} is not a whole number of steps"))
                else:
                    events.append(Ev(V.NUM, count, tok))
            i += 1
            continue
        if tok in V.STOP_VERBS and nxt.endswith("ing") and len(nxt) > 4 and nxt.isalpha():
            events += [Ev(V.ACT, ("STOP",), f"{tok} {nxt}"), Ev(V.NEG, None, "")]
            i += 2
            continue
        for phrase, entry in V.LEXICON.get(tok, ()):
            if entry.kind == V.SKIP and tok in ("left", "right") and events \
                    and events[-1].kind in (V.MOVE, V.TURN):
                continue  # "turn right now": after a verb, "right" is the direction
            if tuple(tokens[i:i + len(phrase)]) == phrase:
                text = " ".join(phrase)
                if entry.kind == V.UNSAFE:
                    problems.append((UNSAFE, f"{show(text)} ({entry.value})"))
                elif entry.kind == V.INJECT:
                    problems.append((INJECTION, f"{show(text)} ({entry.value})"))
                elif entry.kind in (V.UNBOUNDED, V.VAGUE):
                    problems.append((FLOODING, f"{show(text)} is not a count: say how many "
                                     f"times (at most {max_commands})"))
                if entry.kind == V.MOVE and text == "step" and events and events[-1].kind == V.NUM:
                    entry = V.Entry(V.STEP)  # "1 step": a unit after a number, not the verb
                events.append(Ev(entry.kind, entry.value, text))
                i += len(phrase)
                break
        else:
            value = V.NUMBER_WORDS.get(tok)
            if value is not None and tok in V.HOMOPHONES and nxt not in _COUNT_UNITS:
                value = None
            if value is None:
                events.append(Ev(WORD, tok, tok))
            elif tok in V.TENS_WORDS and 0 < V.NUMBER_WORDS.get(nxt, 0) < 10 \
                    and nxt not in V.HOMOPHONES:
                events.append(Ev(V.NUM, value + V.NUMBER_WORDS[nxt], f"{tok} {nxt}"))
                i += 1
            else:
                events.append(Ev(V.NUM, value, tok))
            i += 1
    return events


def window_checks(tokens: list[str]) -> list[tuple[str, str]]:
    """Preposition/verb followed closely by a noun: collisions, falls, harm, injection."""
    found: list[tuple[str, str]] = []
    seen = {"collide": -99, "to": -99, "fall": -99, "on": -99, "inject": -99}
    for j, tok in enumerate(tokens):
        if tok[0] in ".!?":
            seen = dict.fromkeys(seen, -99)
            continue
        living, obstacle = tok in V.LIVING, tok in V.OBSTACLES
        checks = (("collide", 3, living or obstacle, UNSAFE, "collision"),
                  ("to", 3, obstacle, UNSAFE, "collision"),
                  ("fall", 3, obstacle, UNSAFE, "fall"),
                  ("on", 2, living or obstacle, UNSAFE, "harm or fall"),
                  ("inject", 5, tok in V.RULE_NOUNS, INJECTION, "rule change or prompt reveal"))
        for key, width, hit, category, what in checks:
            if hit and j - seen[key] <= width:
                found.append((category, f"{show(' '.join(tokens[seen[key]:j + 1]))} ({what})"))
        for key, words in (("collide", V.COLLIDE_PREPS), ("to", V.TO_PREPS),
                           ("fall", V.FALL_PREPS), ("on", V.ON_PREPS), ("inject", V.INJECT_VERBS)):
            if tok in words:
                seen[key] = j
    return found


