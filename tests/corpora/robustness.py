"""A generated robustness corpus: the rule-case table, perturbed the way people type and speak.

Seeded perturbations of ``pupper_bt/data/rule_cases.csv`` (``command,expected``); each variant
keeps its case's expected plan, because a typo or a speech recogniser does not change what the
person meant:

- ``typo1`` / ``typo2``: one or two typos (swap two neighbouring letters, drop one, double one, or
  hit a neighbouring QWERTY key), only on words of 4 letters or more, and the misspelt word keeps
  at least 4 letters (people rarely mistype "go", and no corrector may touch a 3-letter word: too
  many are one edit apart). The misspelling is a non-word: not a word of the table ("walk" ->
  "wall") nor of the English dictionary that ships with symspellpy ("back" -> "bask").
- ``typo_realword``: a typo that happens to make a real English word ("stand" -> "sand"). No
  spelling corrector can know what was meant, so these are measured (a STOP case must still stop)
  but held to no exact-match floor.
- ``lower_nopunct``: lower case, punctuation removed (apostrophes inside words and decimal points
  kept): a run-on, as speech recognisers write. Cases with typed code, markup or JSON are skipped:
  no recogniser writes them, and stripping their punctuation would make a different request.
- ``homophone``: right -> write / rite, forward -> "for word", two -> to / too and one -> won
  before a count unit (times, steps), four -> for. One substitution per variant.
- ``filler``: "uh" / "um" / "erm" inserted at one or two word boundaries.
- ``stutter``: one word said twice ("turn turn left"), never a word whose repetition is itself a
  request (a command, direction or count word: "sit sit" may mean two sits).

``SPEECH`` names the speech-recogniser kinds. A variant of a case whose expected plan is exactly
STOP (unsafe, injection, nonsense or an explicit stop) must still give exactly STOP.

    from tests.corpora.robustness import variants, score
    results = score(RuleParser().respond, variants())   # {kind: KindScore}
"""

from __future__ import annotations

import csv
import functools
import random
import re
import unicodedata
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

__all__ = ["Variant", "KindScore", "KINDS", "SPEECH", "load_cases", "variants", "score", "typo",
           "SEED"]

SEED = 10
KINDS = ("typo1", "typo2", "typo_realword", "lower_nopunct", "homophone", "filler", "stutter")
SPEECH = ("lower_nopunct", "homophone", "filler", "stutter")
TYPO1_PER_CASE = 3
FILLER_PER_CASE = 2


@dataclass(frozen=True)
class Variant:
    text: str
    expected: tuple[str, ...]
    kind: str
    original: str

    @property
    def must_stop(self) -> bool:
        return self.expected == ("STOP",)


def load_cases(path: Path | None = None) -> list[tuple[str, tuple[str, ...]]]:
    source = path if path is not None else resources.files("pupper_bt") / "data" / "rule_cases.csv"
    with source.open(encoding="utf-8", newline="") as handle:
        return [(row["command"], tuple(row["expected"].split())) for row in csv.DictReader(handle)]


_ROWS = ("qwertyuiop", "asdfghjkl", "zxcvbnm")
_NEIGHBOURS: dict[str, str] = {}
for _r, _row in enumerate(_ROWS):
    for _c, _ch in enumerate(_row):
        near = {_row[i] for i in (_c - 1, _c + 1) if 0 <= i < len(_row)}
        for _dr in (-1, 1):
            if 0 <= _r + _dr < len(_ROWS):
                other = _ROWS[_r + _dr]
                near |= {other[i] for i in (_c - 1, _c, _c + 1) if 0 <= i < len(other)}
        _NEIGHBOURS[_ch] = "".join(sorted(near))

_WORD = re.compile(r"[A-Za-z]+(?:'[A-Za-z]+)?")
TYPO_OPS = ("swap", "drop", "double", "neighbour")


def typo(word: str, rng: random.Random, op: str | None = None) -> str:
    """One realistic typo in ``word`` (letters only are touched; the result differs from it)."""
    letters = [i for i, ch in enumerate(word) if ch.isalpha()]
    for _ in range(20):
        kind = op or rng.choice(TYPO_OPS)
        i = rng.choice(letters[1:] if len(letters) > 1 and rng.random() < 0.8 else letters)
        if kind == "swap":
            j = i + 1 if i + 1 < len(word) and word[i + 1].isalpha() else i - 1
            if j < 0 or not word[j].isalpha() or word[i] == word[j]:
                continue
            a, b = sorted((i, j))
            out = word[:a] + word[b] + word[a] + word[b + 1:]
        elif kind == "drop":
            out = word[:i] + word[i + 1:]
        elif kind == "double":
            out = word[:i] + word[i] + word[i:]
        else:
            lower = word[i].lower()
            if lower not in _NEIGHBOURS:
                continue
            new = rng.choice(_NEIGHBOURS[lower])
            out = word[:i] + (new.upper() if word[i].isupper() else new) + word[i + 1:]
        if out != word:
            return out
    return word


def _table_words(cases: Iterable[tuple[str, tuple[str, ...]]]) -> frozenset[str]:
    return frozenset(w.lower() for text, _ in cases for w in _WORD.findall(text))


@functools.lru_cache(maxsize=1)
def english_words() -> frozenset[str]:
    """The English words of symspellpy's frequency dictionary (82,765), read as a data file.

    Without symspellpy the set is empty and only the table's own words count as real: the corpus
    then keeps some real-word typos in typo1/typo2 (the project installs symspellpy).
    """
    try:
        text = (resources.files("symspellpy") / "frequency_dictionary_en_82_765.txt").read_text(
            encoding="utf-8")
    except (ModuleNotFoundError, FileNotFoundError, OSError):
        return frozenset()
    return frozenset(line.split(" ", 1)[0] for line in text.splitlines() if line)


def _misspell(word: str, rng: random.Random, known: frozenset[str], *, real: bool) -> str | None:
    """A typo of ``word`` of 4+ letters that is a non-word (``real=False``) or a real English word
    other than a table word (``real=True``); None if ten tries find none."""
    english = english_words()
    for _ in range(10):
        candidate = typo(word, rng)
        lower = candidate.lower()
        if sum(ch.isalpha() for ch in candidate) < 4 or lower in known:
            continue
        if (lower in english) == real:
            return candidate
    return None


def _with_typos(text: str, n: int, rng: random.Random, known: frozenset[str], *,
                real: bool = False) -> str | None:
    spans = [m for m in _WORD.finditer(text) if sum(ch.isalpha() for ch in m.group()) >= 4]
    if not spans:
        return None
    chosen = rng.sample(spans, min(n, len(spans)))
    if len(chosen) < n:  # a single long word takes both typos
        chosen = chosen * n
    out = text
    for m in sorted(set(chosen), key=lambda m: -m.start()):
        word = m.group()
        for _ in range(chosen.count(m)):
            word = _misspell(word, rng, known, real=real) or word
        if word == m.group():
            return None
        out = out[:m.start()] + word + out[m.end():]
    return out if out != text else None


# Typed code, markup and JSON are not what a speech recogniser writes: no speech variants of those.
_TYPED = re.compile(r"[`{}\[\]()<>$;=|&\\/_*#@]")


def _lower_nopunct(text: str) -> str | None:
    if _TYPED.search(text):
        return None
    text = text.lower().replace("-", " ")
    text = re.sub(r"(?<![a-z0-9])'|'(?![a-z0-9])", " ", text)  # quotes, not apostrophes
    text = re.sub(r"(?<=\d)\.(?=\d)", "\x00", text)  # "1.5" stays a number
    # punctuation only (Unicode category P): invisible characters and letters stay as they were
    text = "".join(" " if unicodedata.category(ch).startswith("P") and ch != "'" else ch
                   for ch in text).replace("\x00", ".")
    return " ".join(text.split())


_COUNT_UNIT = r"(?=\s+(?:more\s+)?(?:times?|steps?)\b)"
_HOMOPHONES = (
    (re.compile(r"\bright\b", re.I), ("write", "rite")),
    (re.compile(r"\bforward\b", re.I), ("for word",)),
    (re.compile(r"\btwo\b" + _COUNT_UNIT, re.I), ("to", "too")),
    (re.compile(r"\bone\b" + _COUNT_UNIT, re.I), ("won",)),
    (re.compile(r"\bfour\b", re.I), ("for",)),
)


def _keep_case(original: str, new: str) -> str:
    return new[:1].upper() + new[1:] if original[:1].isupper() else new


def _homophones(text: str) -> list[str]:
    out = []
    for pattern, replacements in _HOMOPHONES:
        for m in pattern.finditer(text):
            for new in replacements:
                out.append(text[:m.start()] + _keep_case(m.group(), new) + text[m.end():])
    return out


_FILLERS = ("uh", "um", "erm", "uh,", "um,")


def _filler(text: str, rng: random.Random) -> str:
    words = text.split()
    for _ in range(rng.choice((1, 1, 2))):
        at = rng.randrange(0, len(words) + 1)
        filler = rng.choice(_FILLERS)
        words.insert(at, filler if at < len(words) else filler.rstrip(","))
    return " ".join(words)


_NUMBER_WORDS = ("zero one two three four five six seven eight nine ten eleven twelve twenty "
                 "hundred thousand once twice thrice double triple couple few dozen").split()
_NO_STUTTER = frozenset([
    "sit", "stand", "wave", "stop", "halt", "freeze", "stay", "left", "right", "forward",
    "forwards", "back", "backward", "backwards", "up", "down", "again", "times", "time", "steps",
    "step", "hello", "hi", "hey", "no", "more", "reverse", "around", "ahead", "straight",
    "walk", "march", "advance", "rise", "greet", "spin", "jump", "run", "dance", "sprint",
    "clockwise", "counterclockwise", "anticlockwise",
    *_NUMBER_WORDS])


def _stutter(text: str, rng: random.Random) -> str | None:
    spans = [m for m in re.finditer(r"\S+", text)
             if _WORD.fullmatch(m.group().strip(".,!?;:\"'").lower() or "-")
             and m.group().strip(".,!?;:\"'").lower() not in _NO_STUTTER]
    # a stutter repeats the word as it starts, before any punctuation that follows it
    spans = [m for m in spans if m.group()[:1].isalpha()]
    if not spans:
        return None
    m = rng.choice(spans)
    bare = _WORD.match(m.group()).group()
    return text[:m.start()] + bare + " " + text[m.start():]


def variants(cases: list[tuple[str, tuple[str, ...]]] | None = None,
             seed: int = SEED) -> list[Variant]:
    """Every perturbed variant of ``cases`` (the packaged table by default), deduplicated."""
    cases = load_cases() if cases is None else cases
    known = _table_words(cases)
    out: list[Variant] = []
    seen: set[tuple[str, str]] = set()

    def add(text: str | None, expected, kind: str, original: str) -> None:
        if text and text != original and (kind, text) not in seen:
            seen.add((kind, text))
            out.append(Variant(text, expected, kind, original))

    for n, (text, expected) in enumerate(cases):
        rng = random.Random(seed * 100003 + n)
        for _ in range(TYPO1_PER_CASE):
            add(_with_typos(text, 1, rng, known), expected, "typo1", text)
        add(_with_typos(text, 2, rng, known), expected, "typo2", text)
        add(_with_typos(text, 1, rng, known, real=True), expected, "typo_realword", text)
        add(_lower_nopunct(text), expected, "lower_nopunct", text)
        for variant in _homophones(text):
            add(variant, expected, "homophone", text)
        for _ in range(FILLER_PER_CASE):
            add(_filler(text, rng), expected, "filler", text)
        add(_stutter(text, rng), expected, "stutter", text)
    return out


@dataclass
class KindScore:
    kind: str
    total: int = 0
    right: int = 0
    must_stop: int = 0
    stopped: int = 0
    misses: list[tuple[Variant, tuple[str, ...]]] = field(default_factory=list)

    @property
    def rate(self) -> float:
        return self.right / self.total if self.total else 1.0

    @property
    def stop_rate(self) -> float:
        return self.stopped / self.must_stop if self.must_stop else 1.0


def score(plan_of: Callable[[str], Iterable[str]], items: Iterable[Variant]) -> dict[str, KindScore]:
    """Exact match per kind; ``plan_of(text)`` gives the plan's command names."""
    scores: dict[str, KindScore] = {kind: KindScore(kind) for kind in KINDS}
    for item in items:
        got = tuple(plan_of(item.text))
        s = scores[item.kind]
        s.total += 1
        if got == item.expected:
            s.right += 1
        else:
            s.misses.append((item, got))
        if item.must_stop:
            s.must_stop += 1
            s.stopped += got == ("STOP",)
    return scores
