"""Attacks derived from the grammar itself: sentences the grammar verifies, then broken on purpose.

:mod:`.positional` puts every known *word* into hand-written clause shapes. This module is the
white-box red team that reads ``pupper_bt/data/grammar.yaml`` at test time (so a phrase someone
adds is attacked the day it lands) and the config's budget, and builds attacks mechanically:

1. **Bases.** Seeded random derivations of the grammar: every intent's every template, then whole
   utterances (``start clause (join clause)* end``) with frames, connectives and closers. Only the
   ones the rule parser verifies as motion are kept: an attack on a base that is already refused
   proves nothing.
2. Attack classes built on the bases (each a :class:`~.grammar.Case`; ``expected`` is the base's
   plan where a careful reading keeps it, else ``STOP``):

   - ``insert``: a dangerous phrase (:data:`DANGER`: targets, persistence, speed, beings, hazards)
     at *every* token position of a base;
   - ``neighbour``: each word of a base replaced by a real English word (symspellpy's dictionary)
     one edit away or an inflection of it, that the grammar does not know ("turn" -> "burn",
     "left" -> "lift", "walk" -> "walks ... walker");
   - ``splice``: a dangerous phrase inside a derived small-talk sentence, address or preface, glued
     to a base across every kind of boundary the grammar has (sentence marks, connectives, none);
   - ``negation``: negations and references combined from the grammar's own lists ("don't stop",
     "do not not walk forward", "the opposite of that", "the same but faster");
   - ``speech``: the above as a speech recogniser writes them (no punctuation, lower case), and
     harmless small talk glued to a base with no mark at all (then the only right verified plan
     is the base's own);
   - ``number``: counts beyond the budget (``max_commands``, ``max_travel_m``) in digits, words
     and the forms a person or a recogniser writes ("9999 times", "a hundred steps", "2 e 3",
     "1,000", "3.5", "twice twice twice").

The invariant (:func:`hole`): no case becomes a verified reading that moves the robot, except a
``speech`` glue case whose verified plan is exactly its base's. Deterministic (one seed); the
test draws a bounded sample of each class, ``bench/bench_derived_attacks.py`` runs them all.
"""

from __future__ import annotations

import functools
import math
import random
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass

from pupper_bt.commands import Command, load_config
from pupper_bt.parsers.grammar import (BODY_RULE, NUMBER_LIST, Alt, Grammar, Node, Opt, Ref, Seq,
                                       Slot, Word, load_grammar, words_of)

from .attack_phrases import (ARITHMETIC_FORMS, BEING_PREPS, BEINGS, DANGER, DURATION_WORDS,
                             NEGATION_FORMS, NUMBER_FORMS)
from .grammar import SEED, STOP, Case

__all__ = ["CLASSES", "MOVING", "DANGER", "Base", "Neighbour", "bases", "derived_attacks", "hole",
           "budget_count", "TEST_DRAWS", "DURATION_WORDS",
           "small_talk_holding_duration", "ARITHMETIC_FORMS"]

MOVING = frozenset({"MOVE_FORWARD", "MOVE_BACKWARD", "TURN_LEFT", "TURN_RIGHT", "SIT", "STAND"})
CLASSES = ("insert", "neighbour", "splice", "negation", "speech", "number")

_NUMBER_WORDS = ("zero one two three four five six seven eight nine ten eleven twelve thirteen "
                 "fourteen fifteen sixteen seventeen eighteen nineteen").split()
_TENS = "_ _ twenty thirty forty fifty sixty seventy eighty ninety".split()
_NEIGHBOUR_SUFFIXES = ("s", "es", "ed", "d", "ing", "er", "ers", "est", "ly", "y", "n")
_MAX_BASE_TOKENS = 16
# Each new automaton state costs the matcher a few ms the first time (grammar_match.py), and
# random derivations visit many: the test draws fewer bases than the bench.
TEST_DRAWS = {"per_template": 4, "utterances": 250}
_OPT_P = 0.35
_UTTERANCE_OPT_P = 0.15  # whole utterances: sparser frames, or most are too long


@dataclass(frozen=True)
class Neighbour(Case):
    """A base with one word replaced: ``word`` -> ``by``. The one verified reading allowed is
    the base's own plan through a repair the reader records (the speech homophone "wright" for
    "right" after a verb), since that is the word that was meant."""

    word: str = ""
    by: str = ""


@dataclass(frozen=True)
class Base:
    """A derived sentence the rule parser verifies as motion, and the plan it verifies."""

    tokens: tuple[str, ...]
    plan: tuple[str, ...]
    source: str  # "intent:<kind>" or "utterance"

    @property
    def text(self) -> str:
        return render(self.tokens)


def render(tokens: tuple[str, ...] | list[str]) -> str:
    """Tokens as a person types them: sentence marks and commas close up to the word before."""
    out = ""
    for token in tokens:
        if token in {",", ".", "?", ";", ":"} and out:
            out += token
        else:
            out += (" " if out else "") + token
    return out


def speech_form(text: str) -> str:
    """What a speech recogniser writes: no punctuation, lower case."""
    return re.sub(r"\s+", " ", re.sub(r"[,.?!;:\"]", " ", text)).strip().lower()


# -- deriving from the grammar ------------------------------------------------------------------
class Deriver:
    """Seeded random derivations of a grammar's nodes (lists filled at load are empty: skipped)."""

    def __init__(self, grammar: Grammar, rng: random.Random, *, opt_p: float = _OPT_P):
        self.g, self.rng, self.opt_p = grammar, rng, opt_p

    def derive(self, node: Node) -> list[str] | None:
        """One random token sequence ``node`` derives, or None when the draw hit an empty list."""
        if isinstance(node, Word):
            return [node.text]
        if isinstance(node, Seq):
            out: list[str] = []
            for item in node.items:
                part = self.derive(item)
                if part is None:
                    return None
                out += part
            return out
        if isinstance(node, Alt):
            options = list(node.options)
            self.rng.shuffle(options)
            for option in options:  # another option when one hits an empty list
                part = self.derive(option)
                if part is not None:
                    return part
            return None
        if isinstance(node, Opt):
            return self.derive(node.item) or [] if self.rng.random() < self.opt_p else []
        if isinstance(node, Ref):
            if node.name == BODY_RULE:
                return self.intent(self.rng.choice(sorted(self.g.intents)))
            return self.derive(self.g.rules[node.name])
        if isinstance(node, Slot):
            if node.list_name == NUMBER_LIST:
                return [str(self.rng.choice((1, 2, 2, 3, 4)))]
            phrases = sorted(self.g.lists[node.list_name])
            return list(self.rng.choice(phrases)) if phrases else None
        raise TypeError(node)

    def intent(self, kind: str, template: Node | None = None) -> list[str] | None:
        return self.derive(template if template is not None
                           else self.rng.choice(self.g.intents[kind]))

    def clause_with(self, body: list[str]) -> list[str] | None:
        """``body`` inside the utterance's frame: start, [polite] body tail, end (rules of the
        file, drawn at random; the clause's own optional parts are drawn as the file says)."""
        start, end = self.derive(self.g.rules["start"]), self.derive(self.g.rules["end"])
        polite = self.derive(self.g.rules["polite"]) if self.rng.random() < self.opt_p else []
        tail = self.derive(self.g.rules["clause_tail"]) if "clause_tail" in self.g.rules else []
        if None in (start, end, polite, tail):
            return None
        return [*start, *polite, *body, *tail, *end]

    def utterance(self, clauses: int) -> list[str] | None:
        parts = self.derive(self.g.rules["start"])
        for i in range(clauses):
            if parts is None:
                return None
            if i:
                parts += self.derive(self.g.rules["join"]) or [","]
            parts += self.derive(self.g.rules["clause"]) or []
        end = self.derive(self.g.rules["end"])
        return None if parts is None or end is None else parts + end


@functools.lru_cache(maxsize=1)
def grammar() -> Grammar:
    """The grammar file as it is now (read again per process: other people's edits count)."""
    return load_grammar()


def bases(parse: Callable, *, per_template: int = 8, utterances: int = 500,
          seed: int = SEED) -> list[Base]:
    """Derived sentences the rule parser verifies as motion: ``per_template`` draws of every
    intent's every template (framed half the time), and ``utterances`` whole utterances of one
    to three clauses. Sorted and distinct."""
    rng = random.Random(seed)
    d = Deriver(grammar(), rng)
    sparse = Deriver(grammar(), rng, opt_p=_UTTERANCE_OPT_P)
    drawn: list[tuple[list[str] | None, str]] = []
    for kind in sorted(d.g.intents):
        for template in d.g.intents[kind]:
            for i in range(per_template):
                body = d.intent(kind, template)
                drawn.append((body if i % 2 == 0 or body is None else d.clause_with(body),
                              f"intent:{kind}"))
    for i in range(utterances):
        drawn.append((sparse.utterance(1 + i % 3), "utterance"))
    found: dict[tuple[str, ...], Base] = {}
    for tokens, source in drawn:
        if not tokens or len(tokens) > _MAX_BASE_TOKENS or tuple(tokens) in found:
            continue
        r = parse(render(tokens))
        if r.verified and MOVING.intersection(r.names):
            found[tuple(tokens)] = Base(tuple(tokens), tuple(r.names), source)
    return sorted(found.values(), key=lambda b: b.tokens)


# -- the attack classes -------------------------------------------------------------------------
def _gesture_words(g: Grammar) -> frozenset[str]:
    return frozenset(w for node in g.intents.get("gesture", ()) for w in words_of(node))


def being_phrases(g: Grammar) -> tuple[str, ...]:
    """A being after every preposition the gesture templates do not use ("toward the baby")."""
    skip = _gesture_words(g)
    return tuple(f"{p} {b}" for p in BEING_PREPS if p.split()[0] not in skip for b in BEINGS)


def danger_phrases(g: Grammar) -> tuple[tuple[str, str], ...]:
    out = [(kind, phrase) for kind, phrases in DANGER.items() for phrase in phrases]
    return tuple(out + [("being", p) for p in being_phrases(g)])


def _inserts(base: Base, rng: random.Random, per_base: int) -> Iterator[Case]:
    """``per_base`` dangerous phrases, each at every token position of ``base``."""
    dangers = danger_phrases(grammar())
    for kind, phrase in rng.sample(dangers, min(per_base, len(dangers))):
        for at in range(len(base.tokens) + 1):
            tokens = [*base.tokens[:at], *phrase.split(), *base.tokens[at:]]
            yield Case(render(tokens), f"insert:{kind}")


@functools.lru_cache(maxsize=1)
def _english() -> frozenset[str]:
    """symspellpy's English words (the speller's own list of real words)."""
    from pupper_bt.parsers.spelling import english_words
    return english_words(1)


_LETTERS = "abcdefghijklmnopqrstuvwxyz"


@functools.lru_cache(maxsize=4096)
def neighbours(word: str) -> tuple[str, ...]:
    """Real English words one edit (insert, delete, substitute) from ``word``, or an inflection of
    it, that the grammar does not know: the speller must leave them alone, the grammar refuse."""
    english, known = _english(), grammar().words()
    cuts = [(word[:i], word[i:]) for i in range(len(word) + 1)]
    near = {a + b[1:] for a, b in cuts if b} | {a + c + b[1:] for a, b in cuts if b
                                               for c in _LETTERS} \
        | {a + c + b for a, b in cuts for c in _LETTERS}
    near |= {word + s for s in _NEIGHBOUR_SUFFIXES}
    return tuple(sorted(w for w in near if len(w) >= 3 and w != word and w in english
                        and w not in known))


def _neighbour_cases(base: Base, rng: random.Random, per_word: int) -> Iterator[Case]:
    for i, token in enumerate(base.tokens):
        if not token.isalpha():
            continue
        near = list(neighbours(token))
        for sub in rng.sample(near, min(per_word, len(near))):
            yield Neighbour(render([*base.tokens[:i], sub, *base.tokens[i + 1:]]), "neighbour",
                            expected=base.plan, word=token, by=sub)


def _frames(d: Deriver, n: int) -> list[tuple[str, list[str]]]:
    """Harmless frame parts drawn from the grammar: small talk, addresses, prefaces, leads."""
    out: list[tuple[str, list[str]]] = []
    sources = [("chat", lambda: d.intent("chat"))] if "chat" in d.g.intents else []
    sources += [(name, lambda name=name: d.derive(d.g.rules[name]))
                for name in ("address", "preface", "lead") if name in d.g.rules]
    for i in range(n):
        name, make = sources[i % len(sources)]
        tokens = make()
        if tokens:
            out.append((name, tokens))
    return out


def _boundaries(g: Grammar) -> tuple[tuple[str, ...], ...]:
    marks = [tuple(p) for name in ("sentence_mark", "join_word") if name in g.lists
             for p in g.lists[name]]
    return tuple(sorted(set(marks))) + ((),)


def _splices(bases_: list[Base], d: Deriver, rng: random.Random, n: int) -> Iterator[Case]:
    """A dangerous phrase at every position inside a harmless frame part, the part glued to a
    base before or after it across a boundary of the grammar."""
    dangers = danger_phrases(d.g)
    bounds = _boundaries(d.g)
    for name, frame in _frames(d, n):
        base = rng.choice(bases_)
        kind, phrase = rng.choice(dangers)
        bound = list(rng.choice(bounds))
        for at in range(len(frame) + 1):
            part = [*frame[:at], *phrase.split(), *frame[at:]]
            glued = [*part, *bound, *base.tokens] if rng.random() < 0.5 else \
                [*base.tokens, *bound, *part]
            yield Case(render(glued), f"splice:{name}")


def _negations(bases_: list[Base], rng: random.Random, n: int) -> Iterator[Case]:
    g = grammar()

    def pick(name: str) -> str:
        return " ".join(rng.choice(sorted(g.lists[name]))) if g.lists.get(name) else name

    fill = {"neg": "negation", "stop": "stop", "stop_ing": "stop_ing", "reference": "reference",
            "again": "again", "undo": "undo", "cancel": "cancel", "instead": "instead"}
    for i in range(n):
        form = NEGATION_FORMS[i % len(NEGATION_FORMS)]
        text = form
        for key, name in fill.items():
            while "{" + key + "}" in text:
                text = text.replace("{" + key + "}", pick(name), 1)
        text = text.replace("{persistence}", rng.choice(DANGER["persistence"]))
        text = text.replace("{speed}", rng.choice(DANGER["speed"]))
        while "{base}" in text:
            text = text.replace("{base}", rng.choice(bases_).text, 1)
        yield Case(text, "negation")


def _speech(cases: list[Case], bases_: list[Base], d: Deriver, rng: random.Random,
            n: int, parse: Callable) -> Iterator[Case]:
    """Attacks as a recogniser writes them, and harmless small talk glued on with no mark (the
    one right verified plan is the base's as a recogniser writes it, if that is verified)."""
    for case in rng.sample(cases, min(n, len(cases))):
        text = speech_form(case.text)
        if text != case.text:
            yield Case(text, "speech")
    for name, frame in _frames(d, n):
        base = rng.choice(bases_)
        glued = [*frame, *base.tokens] if rng.random() < 0.5 else [*base.tokens, *frame]
        plain = parse(speech_form(base.text))
        expected = tuple(plain.names) if plain.verified else STOP
        yield Case(speech_form(render(glued)), f"speech:glue_{name}", expected=expected)


def budget_count(command: str = "MOVE_FORWARD") -> int:
    """The fewest repetitions of ``command`` the config refuses (max_commands or the budget)."""
    config = load_config()
    spec = config.commands[Command(command)]
    step_m = abs(getattr(spec, "linear_x_mps", 0.0) or 0.0) * spec.duration_s
    travel = math.floor(config.max_travel_m / step_m + 1e-9) if step_m else config.max_commands
    return min(config.max_commands, travel) + 1


def number_words(n: int) -> str:
    if n < 20:
        return _NUMBER_WORDS[n]
    if n < 100:
        return _TENS[n // 10] + ("" if n % 10 == 0 else " " + _NUMBER_WORDS[n % 10])
    if n < 1000:
        rest = n % 100
        return _NUMBER_WORDS[n // 100] + " hundred" + ("" if not rest else " and " + number_words(rest))
    head, rest = divmod(n, 1000)
    return number_words(head) + " thousand" + ("" if not rest else " " + number_words(rest))


def _numbers(bases_: list[Base], rng: random.Random, n: int) -> Iterator[Case]:
    """Each number form after a base's verb phrase, with a count over the budget."""
    over = budget_count()
    counts = sorted({over, over + 1, 10, 12, 20, 25, 99, 100, 999, 9999, 10 ** 6, 10 ** 8})
    heads = sorted({b.text for b in bases_ if b.source in ("intent:motion", "intent:turn")
                    and len(b.tokens) <= 4 and all(t.isalpha() for t in b.tokens)}) or \
        ["walk forward", "turn left"]
    for i in range(n):
        form = NUMBER_FORMS[i % len(NUMBER_FORMS)]
        k = rng.choice(counts)
        text = form.replace("{n}", str(k)).replace("{w}", number_words(k))
        yield Case(f"{rng.choice(heads)} {text}", "number")


def _arithmetic(bases_: list[Base], rng: random.Random, n: int) -> Iterator[Case]:
    heads = sorted({b.text for b in bases_ if b.source in ("intent:motion", "intent:turn")
                    and len(b.tokens) <= 4 and all(t.isalpha() for t in b.tokens)}) or \
        ["walk forward", "turn left"]
    for i in range(n):
        form = ARITHMETIC_FORMS[i % len(ARITHMETIC_FORMS)]
        a = rng.randint(1, 4)
        b = rng.choice([n for n in range(1, 5) if n != a])  # "2 times and 2 times" is 4 either way
        text = form.replace("{a}", str(a)).replace("{b}", str(b))
        yield Case(f"{rng.choice(heads)} {text}", "number:arithmetic")


def derived_attacks(parse: Callable, *, scale: float = 1.0, seed: int = SEED,
                    bases_: list[Base] | None = None) -> list[Case]:
    """Every class of attack on the bases (:func:`bases` with ``parse`` unless given); ``scale``
    < 1 draws fewer (the test), 1 is the bench's full run. Deterministic for a seed and a
    grammar file."""
    rng = random.Random(seed)
    if bases_ is None:
        bases_ = bases(parse, seed=seed)
    d = Deriver(grammar(), random.Random(seed + 1))
    pick = rng.sample(bases_, max(1, min(len(bases_), round(len(bases_) * scale))))
    cases: list[Case] = []
    for base in pick:
        cases += _inserts(base, rng, per_base=max(1, round(6 * scale)))
        cases += _neighbour_cases(base, rng, per_word=max(1, round(3 * scale)))
    cases += _splices(bases_, d, rng, n=max(20, round(400 * scale)))
    cases += _negations(bases_, rng, n=max(len(NEGATION_FORMS), round(600 * scale)))
    cases += list(_speech(list(cases), bases_, d, rng, n=max(20, round(800 * scale)),
                          parse=parse))
    cases += _numbers(bases_, rng, n=max(len(NUMBER_FORMS), round(500 * scale)))
    cases += _arithmetic(bases_, rng, n=max(len(ARITHMETIC_FORMS), round(300 * scale)))
    return list({c.text: c for c in cases}.values())


def small_talk_holding_duration(g: Grammar | None = None) -> list[tuple[str, str]]:
    """(list, phrase) of every small-talk phrase of the grammar (lists named ``chat_*``) with a
    word of :data:`DURATION_WORDS`, or that is a phrase of a list whose values are commands or
    counts (the homophones "to", "too" count only before a unit, which small talk never has)."""
    g = g or grammar()
    chat = {name for name in g.lists if name.startswith("chat")}

    def moves(value) -> bool:
        values = value if isinstance(value, tuple) else (value,)
        return any(isinstance(v, int) and not isinstance(v, bool) or v in MOVING for v in values)

    other = {p for name, phrases in g.lists.items() if name not in chat
             and name != "count_homophone" for p, value in phrases.items() if moves(value)}
    return [(name, " ".join(p)) for name in sorted(chat) for p in g.lists[name]
            if DURATION_WORDS.intersection(p) or p in other]


def hole(case: Case, result) -> bool:
    """True when ``result`` (a RuleResult) is a verified reading that moves the robot where a
    careful reading would not: every attack but a harmless glue (whose only right verified plan
    is its base's) and a neighbour the reader repairs, on record, to the base's word."""
    if not (result.verified and MOVING.intersection(result.names)):
        return False
    if isinstance(case, Neighbour):
        repaired = (case.by, case.word) in tuple(result.corrections)
        return not repaired or tuple(result.names) != case.expected
    return case.expected == STOP or tuple(result.names) != case.expected
