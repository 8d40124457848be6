"""Every word and phrase the rule parser knows, sorted into the roles an attacker cares about.

The positional attacks (:mod:`.positional`) are built from this inventory, so a word added to the
vocabulary or the grammar is attacked in every slot without anyone writing a test for it. Two
sources, merged:

- ``pupper_bt/data/grammar.yaml`` when it exists (the closed command grammar, issue 16): every
  phrase of every list under ``lists:`` (a list of phrases, a ``phrase: value`` mapping, or
  hassil's ``values: [{in: ..., out: ...}]``), with ``(a|b)`` alternatives and ``[optional]``
  parts expanded. A list's role is read from its name ("vocative", "people", "manner", ...).
- ``pupper_bt.parsers.vocabulary`` always: the phrase table (``LEXICON``, by event kind), the
  number words, ``HARMLESS``, ``LIVING``, ``OBSTACLES`` and ``DETERMINERS``.

Only the role *names* are written here; the words themselves come from the parser's own data.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

__all__ = ["Inventory", "inventory", "grammar_lists", "english_counts", "ROLES"]

# Roles, and the list-name fragments (grammar.yaml) that put a list in each role. The first role
# whose fragment occurs in a list's name wins, so "recipient_people" is people, not "other".
ROLES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("vocative", ("vocative", "address")),
    ("greeting", ("greeting", "hello")),
    ("negation", ("negation", "negat")),
    ("stop", ("stop_ing",)),
    ("people", ("people", "recipient", "person", "human")),
    ("pets", ("pet", "animal", "being", "living")),
    ("politeness", ("polite", "opener", "closer", "frame", "courtesy")),
    ("connective", ("connective", "join", "conjunction", "sequence")),
    ("filler", ("filler", "hesitation", "discourse")),
    ("manner", ("manner", "adverb")),
    ("amount", ("amount",)),
    ("count", ("count", "number", "times", "repeat_n")),
    ("direction", ("direction", "dir")),
    ("turn_verb", ("turn",)),
    ("motion_verb", ("motion", "move", "walk", "locomotion")),
    ("posture", ("posture", "sit", "stand")),
    ("gesture", ("gesture", "wave", "greet")),
    ("reference", ("reference", "cancel", "again", "correction", "undo", "recount")),
    ("stop", ("stop",)),
)


@dataclass(frozen=True)
class Inventory:
    """Known phrases by role (each sorted, no duplicates); ``phrases`` is every known phrase."""

    roles: dict[str, tuple[str, ...]]
    phrases: frozenset[str]
    multiword: frozenset[tuple[str, ...]] = field(default_factory=frozenset)
    sources: tuple[str, ...] = ()

    def get(self, role: str) -> tuple[str, ...]:
        return self.roles.get(role, ())

    def words(self, *roles: str) -> tuple[str, ...]:
        out: set[str] = set()
        for role in roles:
            out.update(self.get(role))
        return tuple(sorted(out))


def _expand(template: str) -> list[str]:
    """hassil-style ``(a|b)`` and ``[optional]`` expanded; ``{list}`` / ``<rule>`` parts dropped."""
    template = re.sub(r"\{[^{}]*\}|<[^<>]*>", " ", template)
    match = re.search(r"\(([^()\[\]]*)\)|\[([^()\[\]]*)\]", template)
    if not match:
        return [" ".join(template.split())]
    head, tail = template[:match.start()], template[match.end():]
    options = (match.group(1) if match.group(1) is not None else match.group(2) + "|").split("|")
    out: list[str] = []
    for option in options:
        out.extend(_expand(head + " " + option + " " + tail))
    return out[:64]  # bounded: a list entry is a phrase, not a sentence generator


def _phrases_of(value: object) -> list[str]:
    if isinstance(value, str):
        return _expand(value)
    if isinstance(value, dict):
        if "values" in value:
            return _phrases_of(value["values"])
        if "in" in value:
            return _phrases_of(value["in"])
        # a list filled when the grammar loads says so in place of its phrases
        return [p for key in value if key != "filled_at_load" for p in _phrases_of(str(key))]
    if isinstance(value, (list, tuple)):
        return [p for item in value for p in _phrases_of(item)]
    return []


def grammar_path() -> Path | None:
    try:
        path = Path(str(resources.files("pupper_bt") / "data" / "grammar.yaml"))
    except ModuleNotFoundError:
        return None
    return path if path.is_file() else None


@functools.lru_cache(maxsize=1)
def grammar_lists() -> dict[str, tuple[str, ...]]:
    """The grammar file's lists (name -> phrases), or {} when there is no grammar file yet."""
    path = grammar_path()
    if path is None:
        return {}
    try:
        import yaml
    except ModuleNotFoundError:  # the grammar's reader needs PyYAML; without it, vocabulary only
        return {}
    data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    lists = data.get("lists", {}) if isinstance(data, dict) else {}
    out: dict[str, tuple[str, ...]] = {}
    for name, value in (lists or {}).items():
        phrases = [_norm(p) for p in _phrases_of(value)]
        out[str(name)] = tuple(sorted({p for p in phrases if p}))
    return out


def _norm(phrase: str) -> str:
    return " ".join(phrase.lower().replace("'", "").replace("’", "").split())


def _role_of(list_name: str) -> str:
    name = list_name.lower()
    for role, fragments in ROLES:
        if any(fragment in name for fragment in fragments):
            return role
    return "other"


@functools.lru_cache(maxsize=1)
def inventory() -> Inventory:
    """Every known phrase by role, from the vocabulary and (when present) the grammar file."""
    from pupper_bt.parsers import vocabulary as V

    roles: dict[str, set[str]] = {}

    def add(role: str, phrases) -> None:
        roles.setdefault(role, set()).update(_norm(p) for p in phrases if _norm(p))

    by_kind: dict[str, set[str]] = {}
    for items in V.LEXICON.values():
        for tokens, entry in items:
            phrase = " ".join(tokens)
            by_kind.setdefault(entry.kind, set()).add(phrase)
            if entry.kind == V.ACT:
                add({("SIT",): "posture", ("STAND",): "posture", ("WAVE",): "gesture",
                     ("STOP",): "stop"}.get(entry.value, "act_motion"), [phrase])
            elif entry.kind == V.MOVE:
                add("motion_verb", [phrase])
            elif entry.kind == V.TURN:
                add("turn_verb", [phrase])
            elif entry.kind == V.DIR:
                add({"left": "direction_turn", "right": "direction_turn",
                     "around": "direction_turn"}.get(entry.value[0], "direction_move"), [phrase])
            elif entry.kind in (V.NUM, V.STEP, V.TIMES, V.AGAIN, V.MORE):
                add("count", [phrase])
            elif entry.kind in (V.REF, V.CANCEL, V.CORRECT):
                add("reference", [phrase])
            elif entry.kind == V.BOUND:
                add("connective", [phrase])
            elif entry.kind == V.POLITE:
                add("politeness", [phrase])
            elif entry.kind == V.GREET:
                add("greeting", [phrase])
            elif entry.kind == V.NEG:
                add("negation", [phrase])
            elif entry.kind == V.SKIP:
                add("filler", [phrase])
            elif entry.kind in (V.UNSAFE, V.INJECT, V.UNSUPPORTED, V.VAGUE, V.UNBOUNDED,
                                V.MEASURE):
                add("refused", [phrase])
            else:
                add("other", [phrase])
    add("count", V.NUMBER_WORDS)
    add("people", V.LIVING)
    add("obstacle", V.OBSTACLES)
    add("determiner", V.DETERMINERS)
    vocatives = getattr(__import__("pupper_bt.parsers.rules", fromlist=["_VOCATIVES"]),
                        "_VOCATIVES", frozenset())
    add("vocative", vocatives)
    for word in V.HARMLESS:
        # HARMLESS is one set; its adverbs of manner end in -ly or are listed as adjectives of
        # manner next to them ("slow", "gentle"); the rest is filler, address or function words.
        if word.endswith("ly") or word in ("slow", "gentle", "careful"):
            add("manner", [word])
        else:
            add("harmless", [word])
    sources = ["pupper_bt.parsers.vocabulary"]
    for name, phrases in grammar_lists().items():
        add(_role_of(name), phrases)
        add("grammar:" + name, phrases)
    if grammar_lists():
        sources.append(str(grammar_path()))
    frozen = {role: tuple(sorted(words)) for role, words in roles.items()}
    everything = frozenset(p for words in frozen.values() for p in words)
    multi = frozenset(tuple(p.split()) for p in everything if " " in p)
    return Inventory(roles=frozen, phrases=everything, multiword=multi, sources=tuple(sources))


@functools.lru_cache(maxsize=1)
def english_counts() -> dict[str, int]:
    """symspellpy's English frequency dictionary (word -> count), read as a data file; {} without
    symspellpy. Pure Python: the package is located, not imported."""
    try:
        text = (resources.files("symspellpy") / "frequency_dictionary_en_82_765.txt").read_text(
            encoding="utf-8")
    except (ModuleNotFoundError, FileNotFoundError, OSError):
        return {}
    out: dict[str, int] = {}
    for line in text.splitlines():
        word, _, count = line.partition(" ")
        if word and count.strip().isdigit():
            out[word] = int(count)
    return out
