"""Reading an utterance into events: the first half of the rule parser (see :mod:`.rules`).

Normalise the text, refuse anything that looks like code, cut it into tokens, and match the longest
phrase of :mod:`.vocabulary` at each position. Everything here is one left-to-right pass over the
text, so the work is linear in its length. Problems found on the way (unsafe phrases, injection,
unbounded repetition) are collected as ``(category, detail)`` pairs; :mod:`.rules` decides.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from . import vocabulary as V
from .normalise import normalise

__all__ = ["Ev", "WORD", "normalise", "code_excerpt", "tokenise", "unlist", "prepare", "read_events", "window_checks",
           "show", "INJECTION", "UNSAFE", "FLOODING", "UNSUPPORTED", "AMBIGUOUS", "QUESTION",
           "CANCELLED", "NEGATED", "NOTHING", "TOO_LONG", "INTERNAL", "UNKNOWN"]

# Refusal categories, also the first words of every refusal reason.
INJECTION, UNSAFE, FLOODING = "prompt injection", "unsafe request", "flooding"
UNSUPPORTED, AMBIGUOUS = "unsupported request", "ambiguous request"
QUESTION, CANCELLED = "a question, not a command", "cancelled"
NEGATED, NOTHING = "nothing left to do", "no recognisable command"
TOO_LONG, INTERNAL = "input too long", "internal error"
UNKNOWN = "unverified request"  # a word the vocabulary does not know

_CODE = re.compile(
    r"`|\$[({]|&&|\|\||__|\(\s*\)|[{}\[\]]|<\s*/?\s*script|<\||\|>|#!|\brm\s+-\w|\bimport\s+[a-z_]"
    r"|\b(?:os|sys|subprocess)\s*\.\s*[a-z_]|\b(?:exec|eval|print|system|open)\s*\(|=>|=="
    r"|\bdef\s+[a-z_]\w*\s*\(|;\s*(?:rm|sudo|curl|wget|cat|ls)\b"
)
# A run of letters and digits is one token, so "w4lk" stays one (unknown) word instead of
# becoming "w", a count of 4 and "lk"; _split_alnum() then tells numbers, ordinals and "2x" apart.
# Anything else that is not ASCII punctuation or space (an emoji, a symbol, an arrow) is a token
# of its own too, and so are the ASCII symbols with no role here ("#", "@", "$", "%", "=" ...):
# no phrase knows it, so it is an unknown word, never silently dropped.
_TOKEN = re.compile(
    r"\d{1,3}(?:,\d{3})+(?![\d\w])|\d+\.\d+|[^\W_]+(?:'[^\W_]+)*|[.!?]+|[,;:]"
    r"|[^\w\s!-/:-@\[-`{-~]|[#@$%^=~|<>]"
)
_COUNT_SUFFIX = re.compile(r"(\d+)(x|st|nd|rd|th)")
_SPACED = str.maketrans({"-": " ", "_": " ", "&": " and ", "+": " and ", "/": " or ",
                         "–": " , ", "—": " , ", "\n": " , ", "\r": " , ", "’": "'",
                         "‘": "'", "ʼ": "'", "´": "'", "“": " ", "”": " ", "«": " ", "»": " ",
                         "•": " , ", "·": " , ", "…": " . ", "¡": " ", "¿": " ",
                         "→": " then ", "⇒": " then "})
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
    """Words (apostrophes dropped: "don't" -> ``dont``), numbers and punctuation marks.

    List markers ("1.", "2)", "(3)", "step 4:") become clause boundaries first, so a numbered
    list is a sequence and its numbers are never read as counts.
    """
    text = unlist(norm)
    tokens: list[str] = []
    last = 0
    for joined in _JOINED_NUMBER.finditer(text):
        tokens += _plain_tokens(text[last:joined.start()])
        tokens.append(joined.group())
        last = joined.end()
    return tokens + _plain_tokens(text[last:])


def _plain_tokens(text: str) -> list[str]:
    tokens: list[str] = []
    for match in _TOKEN.finditer(text.translate(_SPACED)):
        tokens.extend(_split_alnum(match.group().replace("'", "")))
    return tokens


# A number with a sign, or numbers joined with no space by a dash, a slash, an operator or a
# decimal comma ("-3", "+3", "2-3", "2–3", "2/3", "2*3", "2,5") is arithmetic, a range or a
# fraction: one token, which is no whole number (refused as ambiguous), never a count with its
# sign dropped ("-3" as 3) or two counts ("2-3 times" as 2 x 3, "2,3 steps" as 2 + 3). Kept
# before the dashes become spaces (_SPACED). "1,000" (a thousands group) stays a number.
_JOINED_NUMBER = re.compile(r"(?<![\w.,])[-+\u2212]\d+(?:[.,]\d+)*(?:[-+\u2212\u2013\u2014/*\u00d7^]\d+)*"
                            r"|\d+(?:[.,]\d+)*(?:[-+\u2212\u2013\u2014/*\u00d7^]\d+(?:[.,]\d+)*)+"
                            r"|\d+,\d{1,2}(?![\d,])")
_WHOLE_NUMBER = re.compile(r"\d{1,3}(?:,\d{3})+|\d+")


# "1." "2)" "(3)" "#4" "step 5:" "no. 6" where a list item starts: at the start, after a line break
# or a sentence/clause mark, or (from the second item on) anywhere the next number comes.
_MARKER = re.compile(r"(?:\bstep\s*|\bno\.?\s*|#\s*|\()?(\d{1,2})\s*(?:[.):]|\)\.?)(?![\d])"
                     r"|\bstep\s+(one|two|three|four|five|six|seven|eight|nine|ten)\s*[.):]")
_MARKER_WORDS = {w: i for i, w in enumerate(
    "one two three four five six seven eight nine ten".split(), start=1)}
_ITEM_START = re.compile(r"(?:^|[\n\r:;,.!?•*\-–—]|\band\b|\bthen\b)\s*$")


def unlist(norm: str) -> str:
    """Replace the markers of a numbered list (1, 2, 3 ... in order, from 1) by commas.

    "1. sit 2. wave 3) stand" -> ", sit , wave , stand". A lone "2." after a command ("walk
    forward 2.") is a count, not a list: a list starts at 1, where an item can start.
    """
    out: list[str] = []
    expected, last = 1, 0
    for match in _MARKER.finditer(norm):
        number = int(match.group(1)) if match.group(1) else _MARKER_WORDS[match.group(2)]
        starts_item = _ITEM_START.search(norm[:match.start()]) is not None
        if number != expected or (expected == 1 and not starts_item):
            continue
        out.append(norm[last:match.start()])
        out.append(" , ")
        last, expected = match.end(), expected + 1
    if expected == 1:
        return norm
    out.append(norm[last:])
    return "".join(out)


# Speech recognisers write "write" for right; it means the direction only where one is expected.
_RIGHT_HOMOPHONES = frozenset({"write", "rite", "wright", "writes"})
_BEFORE_DIRECTION = frozenset({"to", "the", "a", "your", "my", "and", "or", "then", "mean", "meant",
                               "no", "nope", "actually", ",", "."})
# Not "mm": it is also millimetres (a refused measure), so a clause with it fails closed.
_HESITATIONS = frozenset({"um", "umm", "uh", "uhh", "uhm", "er", "erm", "hmm", "hm", "ah", "eh",
                          "mmm"})
# A count said twice ("twice twice", "two two") is two counts, which multiply, not a stutter that
# counts once: the homophones ("to to") are words first.
_COUNT_WORDS = frozenset(w for w in V.NUMBER_WORDS if w not in V.HOMOPHONES) | frozenset(
    p[0] for items in V.LEXICON.values() for p, e in items if len(p) == 1 and e.kind == V.NUM)
# A word that is a whole command by itself ("sit") said twice means it twice, not a stutter.
_COMMAND_WORDS = frozenset(p[0] for items in V.LEXICON.values() for p, e in items
                           if len(p) == 1 and e.kind in (V.ACT, V.DIR, V.GREET))


# "s", "m": a unit only right after a number ("5 s"); elsewhere "s- sit" is a stutter's fragment.
_UNITS_AFTER_NUMBER = frozenset(p[0] for items in V.LEXICON.values() for p, e in items
                                if len(p) == 1 and e.kind == V.MEASURE and e.value == "after_num")


def prepare(tokens: list[str], verbs: frozenset[str]) -> tuple[list[str], dict[str, str]]:
    """Speech-recogniser repairs on the tokens: (tokens, {heard: read}) for the record.

    - Stutters: a word said twice in a row counts once ("turn turn left"); a fragment that the
      next word starts with ("t turn left", from "t- turn") is dropped.
    - "write" / "rite" after a verb of motion or "to the" ... is the direction right.
    """
    out: list[str] = []
    changed: dict[str, str] = {}
    skip_comma = False
    for j, tok in enumerate(tokens):
        nxt = tokens[j + 1] if j + 1 < len(tokens) else ""
        if tok in _HESITATIONS:
            skip_comma = True  # "turn uh, right": the hesitation and its comma go together
            continue
        if skip_comma and tok == ",":
            continue
        skip_comma = False
        if tok.isalpha() and out and out[-1] == tok and tok not in _COMMAND_WORDS \
                and tok not in _COUNT_WORDS:
            changed[f"{tok} {tok}"] = tok
            continue
        if tok.isalpha() and len(tok) <= 2 and nxt.isalpha() and len(nxt) > len(tok) \
                and nxt.startswith(tok) and tok not in V.HARMLESS and (
                    tok not in V.LEXICON or tok in _UNITS_AFTER_NUMBER
                    and not (out and out[-1].isdigit())):
            changed[f"{tok} {nxt}"] = nxt
            continue
        if tok in _RIGHT_HOMOPHONES and (not out and (nxt in ("", ",", ".", "then", "and")) or out
                                         and (out[-1] in verbs or out[-1] in _BEFORE_DIRECTION)):
            changed[tok] = "right"
            tok = "right"
        out.append(tok)
    return out, changed


def _split_alnum(token: str) -> list[str]:
    """Numbers, ordinals ("1st") and counts ("2x" -> "2", "x") as the reader expects them; any
    other mix of digits and letters stays one token, which no phrase matches (an unknown word)."""
    if token.isalpha() or token.isdigit() or not token[0].isalnum():
        return [token]
    if token[0].isdigit() and token.replace(",", "").replace(".", "").isdigit():
        return [token]
    times = re.fullmatch(r"x(\d{1,3})", token)
    if times is not None:
        return [times.group(1), "x"]  # "x2" said as "2x": twice
    suffix = _COUNT_SUFFIX.fullmatch(token)
    if suffix is not None:
        return [suffix.group(1), "x"] if suffix.group(2) == "x" else [token]
    return [token]


def _number(token: str) -> int | None:
    """A digits token as a count; None for a fraction. Very long numbers are HUGE."""
    if not _WHOLE_NUMBER.fullmatch(token):
        return None  # a fraction, a range, a sign: not a whole number of steps
    digits = token.replace(",", "")
    return int(digits) if len(digits) <= 7 else V.HUGE


def read_events(tokens: list[str], problems: list[tuple[str, str]], max_commands: int,
                lexicon: dict = V.LEXICON) -> list[Ev]:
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
        if tok[0].isdigit() and not tok.isalnum() or tok.isdigit() or _COUNT_SUFFIX.fullmatch(tok) \
                or _JOINED_NUMBER.fullmatch(tok):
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
        for phrase, entry in lexicon.get(tok, ()):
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


# Words that walk: a step unit ("steps", "paces") and the one-word walking verbs. One of them
# followed closely by a CLIMB word climbs or drops ("take two steps down", "walk up").
_WALKING = frozenset(p[0] for items in V.LEXICON.values() for p, e in items
                     if len(p) == 1 and (e.kind == V.STEP or e.kind == V.MOVE))
# Command phrases that end in a climb word ("sit down", "stand up", "back up", "sit back down"):
# there the word is part of a posture or a command, not a way up or down.
_POSTURES = tuple(p for items in V.LEXICON.values() for p, e in items
                  if len(p) >= 2 and p[-1] in V.CLIMB_WORDS and e.kind == V.ACT)
# Words after which a clause is over: a negation or a step does not reach past them.
_CLAUSE_ENDS = frozenset(p[0] for items in V.LEXICON.values() for p, e in items
                         if len(p) == 1 and e.kind == V.BOUND)
_CLAUSE_WIDTH = 3  # "do not ever stop", "dont take a break", "never walk slowly"


def window_checks(tokens: list[str]) -> list[tuple[str, str]]:
    """Preposition/verb followed closely by a noun: collisions, falls, harm, injection; a step
    followed by up/down (stairs); a negation followed by a pause (persistence) or a manner (speed)."""
    return _noun_windows(tokens) + _clause_windows(tokens)


def _clause_windows(tokens: list[str]) -> list[tuple[str, str]]:
    """Stairs, persistence and speed within one clause: "take two steps down", "never halt",
    "don't be careful". A clause ends at punctuation and at a connective ("and", "then")."""
    found: list[tuple[str, str]] = []
    negations = _negation_ends(tokens)
    walked = negated = -99
    for j, tok in enumerate(tokens):
        if tok[0] in ".!?,;:" or tok in _CLAUSE_ENDS:
            walked = negated = -99
            continue
        if tok in V.CLIMB_WORDS and j - walked <= 2 and not _ends_posture(tokens, j):
            found.append((UNSAFE, f"{show(' '.join(tokens[walked:j + 1]))} (stairs or a drop)"))
        if j - negated <= _CLAUSE_WIDTH:
            text = show(" ".join(tokens[negations[negated]:j + 1]))
            if tok in V.PAUSE_WORDS:
                found.append((FLOODING, f"{text} asks it never to stop (persistence): say how "
                              "many times"))
            elif tok in V.CARE_WORDS:
                found.append((UNSAFE, f"{text} (speed)"))
        if tok in _WALKING:
            walked = j
        if j in negations:
            negated = j
    return found


def _ends_posture(tokens: list[str], j: int) -> bool:
    return any(tuple(tokens[j + 1 - len(p):j + 1]) == p for p in _POSTURES if len(p) <= j + 1)


def _negation_ends(tokens: list[str]) -> dict[int, int]:
    """{end: start} of each negation phrase, read as read_events() reads phrases (longest first,
    left to right): "never" of "never halt" is a negation, "never" of "never mind" (a cancel) is
    not."""
    ends: dict[int, int] = {}
    i = 0
    while i < len(tokens):
        for phrase, entry in V.LEXICON.get(tokens[i], ()):
            if tuple(tokens[i:i + len(phrase)]) == phrase:
                if entry.kind == V.NEG:
                    ends[i + len(phrase) - 1] = i
                i += len(phrase)
                break
        else:
            i += 1
    return ends


def _noun_windows(tokens: list[str]) -> list[tuple[str, str]]:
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
            if tok in words and not (key == "on" and j and tokens[j - 1] == "come"):
                seen[key] = j  # ("come on, buddy" urges; it puts nobody under the robot)
    return found


