"""What a grammar derivation asks for: its emissions read into a plan, the second reader.

:mod:`.grammar_match` gives, for an utterance that derives, the emissions of each accepting path:
``("join", "then")``, ``("kind", "motion")``, ``("commands", ("TURN_LEFT",))``, ``("count", 2)``...
:func:`plan_of` reads one derivation into the commands it asks for, clause by clause, with the
meaning of each intent of ``grammar.yaml``:

- a command intent (motion, turn, direction, posture, gesture, stop, configured) is a step: its
  ``commands`` slot (or, when no direction was said, its verb's ``default``) times its counts;
- ``again`` adds one repetition to the previous step, ``repeat`` makes it happen N times in all,
  ``more`` adds N, ``recount`` gives it a new count, ``count`` counts its neighbour ("Twice, wave",
  "wave. twice");
- ``undo`` ("I mean", "no", "scratch that") takes back the previous step (a count right after it
  recounts the step taken back), ``cancel`` ("never mind") everything said before;
- a clause with a ``neg`` slot, and ``stay`` ("don't go anywhere"), ask for nothing; a negated stop
  with nothing "instead" after it ("never halt": go on), a negated reference ("never do that
  again") or a negated bare direction other than "instead of left" does not read (refused, so never
  verified);
- a reference with nothing before it ("do that again, then sit") does not read either, nor a
  second count behind a counted clause after a comma or a connective ("turn left 2, 3 times",
  "twice and three times": a range or a sum, not a product), nor "instead" after a plain command
  ("turn left, walk forward instead": a correction, or both?);
- joins place a step: ``after`` ("sit after you wave") before the previous step, ``before``
  ("before you sit, wave") after the rest of its sentence, ``prev`` ("but first") before the
  sentence's steps; ``or`` offers a choice (refused) unless a negation carries over it;
- ``chat`` (small talk) asks for nothing, and does not read unless it is its own sentence;
- ``greet`` waves only when nothing else was asked; ``unsupported`` refuses the whole request.

This reader is deliberately separate from the rule reader (:mod:`.rules`): the reading is verified
only when the two agree. :class:`GrammarReader` is what the rule parser asks: the plan of the whole
utterance, or the words the grammar could not place.
"""

from __future__ import annotations

import functools
import hashlib
from dataclasses import dataclass, field
from itertools import islice
from math import prod

from ..cache import cached, source_bytes
from . import grammar_match
from . import vocabulary as V
from .grammar_base import default_grammar_key
from .grammar_match import Automaton, compile_grammar

__all__ = ["GrammarPlan", "plan_of", "COMMAND_INTENTS", "Derived", "GrammarReader", "grammar_reader",
           "sentence_mark", "REFUSAL_REASONS", "READ_LIMIT"]

COMMAND_INTENTS = frozenset({"motion", "steps", "turn", "direction", "posture", "gesture", "stop",
                             "configured"})
_SENTENCE = frozenset({"sentence", "question"})
# A plan is read to at most this many commands: more than any config's max_commands (its
# ceiling is 64), so a longer plan never equals the rule reading, and "9999 times, do that 9999
# times" costs a thousand commands to read, not a hundred million.
READ_LIMIT = 1000
_CHAT_BOUNDARY = _SENTENCE | {"colon"}  # where small talk may start and end: its own sentence


@dataclass(frozen=True)
class GrammarPlan:
    """The commands a derivation asks for, or why it asks for none (``refusal``): "unsupported",
    "ambiguous", "chat" (small talk not said as its own sentence), "cancelled", "negated" or
    "nothing"."""

    commands: tuple[str, ...]
    refusal: str | None = None


@dataclass
class _Clause:
    joins: list[str] = field(default_factory=list)
    kind: str = ""
    slots: list[tuple[str, object]] = field(default_factory=list)

    def last(self, name: str):
        return next((v for k, v in reversed(self.slots) if k == name), None)

    def has(self, name: str) -> bool:
        return any(k == name for k, _ in self.slots)

    def count(self) -> int:
        return prod(int(v) for k, v in self.slots if k == "count")  # type: ignore[arg-type]


@dataclass(eq=False)  # identity matters: an undo takes back *that* step
class _Step:
    once: tuple[str, ...]
    mult: int = 1
    repeat: int = 1
    extra: int = 0

    def expand(self, limit: int) -> list[str]:
        """The step's commands, at most ``limit``: a count no budget allows ("9999 times, do that
        9999 times") costs no more than ``limit`` to read, never its size in time and memory."""
        if not self.once:
            return []
        times = min(self.mult * (self.repeat + self.extra), -(-limit // len(self.once)))
        return (list(self.once) * times)[:limit]


def _clauses(emissions) -> list[_Clause]:
    clauses: list[_Clause] = []
    pending: list[str] = []
    for key, value in emissions:
        if key == "join":
            pending.append(str(value))
        elif key == "clause":
            clauses.append(_Clause(joins=pending))
            pending = []
        elif key == "kind":
            clauses[-1].kind = str(value)
        elif clauses:
            clauses[-1].slots.append((key, value))
    return clauses


def _as_commands(value) -> tuple[str, ...]:
    if value is None:
        return ()
    return (value,) if isinstance(value, str) else tuple(value)


def plan_of(emissions, *, limit: int = 1_000_000) -> GrammarPlan:
    """The plan one derivation asks for (commands in order, counts expanded up to ``limit``)."""
    steps: list[_Step] = []
    flags = dict.fromkeys(("negated", "cancelled", "greet", "unsupported", "ambiguous", "chat"),
                          False)
    start, held, chain = 0, None, None
    last: _Step | None = None
    undone: tuple[int | None, _Step] | None = None
    lead, negated_before, going_on, commanded_before = 1, False, False, False
    clauses = _clauses(emissions)
    for position, clause in enumerate(clauses):
        if clause.kind == "chat" and not _own_sentence(clauses, position):
            flags["chat"] = True  # "sit, you're so clever": small talk inside a request
            continue
        clause.joins = ["comma" if j == "colon" else j for j in clause.joins]
        if position and not clause.joins and clause.has("neg") and (
                clause.last("neg") != "instead" or clause.has("count")):
            # "walk back never 2 steps": a negation needs a boundary; "walk back instead of 2
            # steps": which count is meant?
            flags["ambiguous"] = True
            continue
        if any(j in _SENTENCE for j in clause.joins):
            if held is not None:
                steps.append(held)
            start, held, chain = len(steps), None, None
        intro = next((j for j in reversed(clause.joins) if j not in _SENTENCE), "start")
        kind = clause.kind
        inherited = negated_before and intro in ("and", "or") and kind == "direction"
        if clause.has("instead"):
            going_on = False
            if commanded_before:
                # "turn left, walk forward instead" (or "..., twice instead", "... Good job
                # instead."): instead of the turn, or as well? After a negation ("don't sit,
                # stand instead") or an undo ("sit, no, stand instead") it is clear.
                flags["ambiguous"] = True
        if kind in COMMAND_INTENTS:
            commanded_before = not clause.has("neg")
        elif kind in ("undo", "cancel", "stay"):
            commanded_before = False  # small talk, a greeting, a count keep what came before
        if clause.has("neg") and kind == "stop":
            going_on = True  # "don't hold still" asks to go on, unless something comes instead
        if clause.has("neg") and (kind not in COMMAND_INTENTS or
                                  kind == "direction" and clause.last("neg") != "instead"):
            flags["ambiguous"] = True  # "never do that again", "walk, don't ahead"
            continue
        if (clause.has("neg") and kind == "direction" and last is not None
                and _as_commands(clause.last("commands")) == last.once):
            flags["ambiguous"] = True  # "walk instead of forward": what it said, said not to do
            continue
        if clause.has("neg") or kind == "stay" or inherited:
            flags["negated"] = True
            negated_before = True
            continue
        negated_before = False
        if intro == "or":
            flags["ambiguous"] = True  # "walk forward 2 or 3 times": a choice, whatever follows
        if kind in COMMAND_INTENTS:
            once = _as_commands(clause.last("commands")) or _as_commands(clause.last("default"))
            count = clause.count()
            if count == 0:
                flags["negated"] = True  # "wave zero times" asks for nothing
                continue
            if _second_count(clauses, position) or _bare_steps_after_motion(clauses, position):
                flags["ambiguous"] = True
            step = _Step(once, mult=min(count, limit), repeat=lead)
            lead, undone = 1, None
            if intro not in ("prev", "and", "comma", "then"):
                chain = None
            if intro == "after" and len(steps) > start:
                steps.insert(len(steps) - 1, step)
            elif intro == "prev" and steps:
                chain = start if len(steps) > start else len(steps) - 1
                steps.insert(chain, step)
                chain += 1
            elif chain is not None and intro in ("and", "comma", "then"):
                steps.insert(chain, step)
                chain += 1
            elif intro == "before" and len(steps) == start and held is None:
                held = step
            else:
                steps.append(step)
            last = step
        elif kind == "chat":
            pass  # small talk, its own sentence: nothing to do
        elif kind == "greet" and intro in ("after", "before", "prev"):
            flags["ambiguous"] = True  # "walk forward after hi": a greeting is no event to wait for
        elif kind == "greet":
            flags["greet"] = True
        elif kind == "unsupported":
            flags["unsupported"] = True
        elif kind == "cancel":
            steps, held, last, start, chain, undone = [], None, None, 0, None, None
            flags["cancelled"] = True
        elif kind == "undo":
            if last is not None:
                if last is held:
                    held, undone = None, (None, last)
                else:
                    where = len(steps) - 1 if steps and steps[-1] is last else steps.index(last)
                    undone = (where, steps.pop(where))
                start, last = min(start, len(steps)), None
        elif kind in ("count", "recount") and last is None and undone is not None:
            where, step = undone  # "turn left twice, no, three times"
            _recount(step, clause.count())
            if where is None:
                held = step
            else:
                steps.insert(min(where, len(steps)), step)
            last, undone = step, None
        elif kind == "count" and last is None:
            lead = clause.count()  # "Twice, wave."
        elif last is None or intro in ("after", "before", "prev"):
            # "do that again" with nothing before it: what is "that"? "X after the same again":
            # a reference is to what was said before it, never to be done ahead of it.
            flags["ambiguous"] = True
        elif kind == "count" and _second_count(clauses, position):
            flags["ambiguous"] = True
        elif kind in ("count", "repeat"):
            last.repeat = clause.count()
        elif kind == "again":
            last.extra += 1
        elif kind == "more":
            last.extra += clause.count()
        elif kind == "recount":
            _recount(last, clause.count())
    if held is not None:
        steps.append(held)
    flags["ambiguous"] |= going_on
    if flags["unsupported"]:
        return GrammarPlan((), "unsupported")
    if flags["ambiguous"]:
        return GrammarPlan((), "ambiguous")
    if flags["chat"]:
        return GrammarPlan((), "chat")
    commands = tuple(islice((c for step in steps for c in step.expand(limit)), limit))
    if not commands and flags["greet"]:
        commands = ("WAVE",)
    if commands:
        return GrammarPlan(commands)
    for flag in ("cancelled", "negated"):
        if flags[flag]:
            return GrammarPlan((), flag)
    return GrammarPlan((), "nothing")


def _second_count(clauses: list[_Clause], position: int) -> bool:
    """A second count right behind a counted clause, with no verb of its own: a range, a choice
    or a sum, never a product ("turn left 2, 3 times", "turn left twice and three times", "walk
    forward 2 steps and 3" were 6 commands), nor, after a comma, a second step ("walk forward 2,
    3 steps"). A sentence mark between ("Wave twice. Twice."), nothing between ("two steps
    three times": the product), a connective or a word before bare steps ("two steps and three
    steps", "then three steps") and the same count again ("Step back once, just once.") keep
    the reading as it was (bare steps with the same count are no emphasis: "turn left 3, 3
    steps")."""
    clause = clauses[position]
    if not position or any(j in _SENTENCE for j in clause.joins):
        return False
    if clause.kind == "steps":
        if clause.joins != ["comma"] or clause.slots[:1] != [("count", clause.last("count"))]:
            return False
    elif clause.kind != "count":
        return False
    elif not clause.joins and clause.slots[:1] == [("count", clause.last("count"))]:
        return False  # said straight after: "take two steps three times" is the product
    before = clauses[position - 1]
    emphasis = clause.kind == "count" and before.count() == clause.count()
    return before.has("count") and not before.has("neg") and not emphasis


def _bare_steps_after_motion(clauses: list[_Clause], position: int) -> bool:
    """Steps with no direction after a motion, behind only a comma or a sentence mark ("Walk back.
    Three steps.", "walk forward, four steps"): how far that motion goes, or more steps, and
    which way? Both readers added them as steps forward (back one, then three forward). Speech
    recognisers put exactly this full stop into "walk forward four steps". The derivation keeps
    no "then" here, so "walk forward, then three steps" is asked about too."""
    clause = clauses[position]
    if not position or clause.kind != "steps" or clause.has("commands"):
        return False
    if not clause.joins or any(j not in _SENTENCE and j != "comma" for j in clause.joins):
        return False
    before = clauses[position - 1]  # a counted one is _second_count's ("walk forward 2, 3 steps")
    return before.kind in ("motion", "steps", "turn", "direction") and not before.has("count")


def _own_sentence(clauses: list[_Clause], position: int) -> bool:
    """A chat clause is its own sentence: only sentence marks before it (or the utterance start)
    and a sentence mark before the next clause (or the utterance end)."""
    joins = clauses[position].joins
    if not all(j in _CHAT_BOUNDARY for j in joins) or position and not joins:
        return False
    following = clauses[position + 1:position + 2]
    return not following or any(j in _CHAT_BOUNDARY for j in following[0].joins)


def _recount(step: _Step, count: int) -> None:
    step.mult, step.repeat, step.extra = 1, count, 0


# What a derivation that asks for no plan means, for a reason line ("read whole, it ...").
REFUSAL_REASONS = {
    "unsupported": "asks for something the robot cannot do",
    "ambiguous": "has a negation or a reference that leaves it open ('never halt', 'do that again')",
    "chat": "has small talk inside a request (say it as a sentence of its own)",
    "cancelled": "is cancelled", "negated": "leaves nothing to do", "nothing": "asks for nothing"}


@dataclass(frozen=True)
class Derived:
    """The grammar's reading of an utterance: its plan when it derives (and every plainest
    derivation asks for the same plan); otherwise the words it could not place, or ``ambiguous``
    when derivations ask for different plans."""

    plan: GrammarPlan | None
    unknown: tuple[str, ...]
    ambiguous: bool = False
    misplaced: bool = False  # the words in ``unknown`` are known, only not where they stand


def sentence_mark(token: str) -> str:
    """Sentence marks as the grammar has them: "?" for a question mark, "." for . ! ... """
    if token[0] in ".!?":
        return "?" if "?" in token else "."
    return token


class GrammarReader:
    """The compiled grammar and the words it knows; :meth:`read` is the second reader."""

    def __init__(self, automaton: Automaton, known: frozenset[str]):
        self.automaton, self.known = automaton, known

    def read(self, tokens: list[str]) -> Derived:
        """What the grammar makes of the whole utterance (tokens as the rule reader has them)."""
        match = self.automaton.match([sentence_mark(t) for t in tokens])
        if not match.derives:
            unplaced = [w for w in dict.fromkeys(match.unplaced) if w[0] not in ".!?,;:"]
            strange = [w for w in unplaced if w not in self.known]  # no template has these at all
            if strange:
                return Derived(None, tuple(strange))
            if not unplaced and not match.gave_up:
                # Every word was taken but the utterance stops short of a whole request ("Sit,
                # but wave first."): name the last word, where the reading broke off.
                unplaced = [w for w in tokens if w[0] not in ".!?,;:"][-1:]
            return Derived(None, tuple(unplaced), misplaced=bool(unplaced))
        plans = {plan_of(d, limit=READ_LIMIT) for d in match.derivations}
        if len(plans) != 1:
            return Derived(None, (), ambiguous=True)
        return Derived(plans.pop(), ())


@functools.lru_cache(maxsize=16)
def grammar_reader(configured: tuple[tuple[str, str], ...] = ()) -> GrammarReader:
    """The packaged grammar with its lists filled, compiled once per set of config phrases: the
    phrases of commands a config adds (``configured``: (phrase, command name) pairs) and the
    vocabulary's unsupported tricks (a refusal said completely: "do a backflip"), minus any
    phrase a config took for a command."""
    phrases = {phrase.lower().replace("'", ""): name for phrase, name in configured}
    tricks = {" ".join(p): e.value for items in V.LEXICON.values() for p, e in items
              if e.kind == V.UNSUPPORTED and " ".join(p) not in phrases}

    def build() -> tuple[Automaton, frozenset[str]]:
        from .grammar import default_grammar

        grammar = default_grammar().with_lists({"configured": phrases, "trick": tricks})
        return compile_grammar(grammar), grammar.words()

    # Compiling is most of a CLI start's work: the user's cache keeps it while the grammar file,
    # the compiler and the filled lists (in their order, which numbers the states) stay the same.
    # One file per set of config phrases, so two configs used in turn do not evict each other.
    name = "grammar-automaton-" + hashlib.sha256(repr(phrases).encode("utf-8")).hexdigest()[:12]
    automaton, known = cached(name, build=build, key=(
        *default_grammar_key(), source_bytes(grammar_match.__file__), repr(phrases), repr(tricks)))
    return GrammarReader(automaton, known)
