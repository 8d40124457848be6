"""The offline rule parser: a deterministic reading of what a person asked Pupper to do.

It is the CLI's default when no language model is reachable, so it meets the whole command policy
(DESIGN 3.1) on its own; its answer still goes through ``sanitize_commands()`` like any LLM's.

How it reads an utterance, in one linear pass each (steps 1-4 are in :mod:`.rule_lexer`, the
words in :mod:`.vocabulary`):

1. **Normalise**: NFKC, drop invisible format characters (zero-width, bidi), case-fold, map common
   Cyrillic/Greek look-alike letters to Latin, strip accents, drop apostrophes inside words
   ("don't" -> ``dont``). Input over ``MAX_INPUT_CHARS`` is refused before any of this.
2. **Code check**: backticks, ``$(``, ``&&``, ``os.``, ``import x``, ``rm -rf`` ... -> prompt injection.
3. **Tokens -> events**: the longest phrase of :mod:`.vocabulary` at each position becomes an event
   (a command, a motion verb, a direction, a count, a negation, a boundary, an unsafe phrase...).
   Words in no phrase are filler and ignored ("um", "like", "Pupper", "for me").
4. **Window checks** on the raw tokens: "into/toward ... wall|cat" (collision), "off ... table"
   (fall), "on ... cat" (harm), "ignore/print ... instructions" (injection).
5. **Clauses**: sentences split at ``. ! ?``; clauses at commas and "and / then / after that / next /
   finally / but / or / after / before". In each clause, verbs take the direction that follows
   ("go" + "back" = MOVE_BACKWARD), counts bind to the nearest command, and a negation removes the
   rest of its clause.
6. **Plan**: clauses become steps in spoken order, with "X after Y", "before X, Y" and "but first"
   reordered, "do it again" / "twice" applied to the previous step, "never mind" and "I mean" undoing.
7. **Verify**: the same tokens are matched against the closed command grammar
   (:mod:`.grammar_plan`); the reading is verified only when the whole utterance derives and the
   derivation's plan equals the plan of steps 3-6. Two readers: one finds vetoes and refusals
   wherever a word stands, the other places every word.

Refusals (the plan is exactly ``STOP``, ``RuleResult.reason`` says why), strongest first:
prompt injection > unsafe request > flooding > unsupported request > ambiguous request; then, when
nothing was left: a question, cancelled, nothing left to do (all negated), no recognisable command.

Choices made where the policy is silent:

- **Turning around** is two TURN_LEFT ("a full circle" four): a turn command is taken as a quarter
  turn, the lab's unit. The real angle is ``angular_z_radps * duration_s`` in commands_config.json.
- **Unsafe words refuse even when negated** ("don't run into the wall, sit" -> STOP): a speech model
  can drop the "don't", and the parser should not be the one to bet on it.
- **Any speed request is unsafe** ("run", "fast", "quickly", "hurry", "sprint"): speeds are fixed in
  config; someone asking for speed expects more than the robot will safely do.
- **Moving towards people or animals** ("walk toward me", "into the cat"), going to an obstacle
  ("go to the door") or along / around / under one ("walk along the wall") count as collisions;
  "wave to the kids" does not. Anything that looks like code (backticks, ``$(``, ``&&``, braces,
  ``import x``, ``rm -rf``) is prompt injection, even around a valid command.
- **Partly unsupported requests are refused whole**: "move forward and do a backflip" -> STOP, as the
  sanitizer refuses a partly unknown plan. Negated tricks are fine ("don't jump, sit" -> SIT).
- **Measures are refused**: "2 meters", "90 degrees", "5 seconds" -> STOP, because a command moves a
  fixed step; say "2 steps" or "twice". "a little bit" is filler (one step).
- **Vague counts are flooding**: "several / many times", "a lot", "keep going", "until ..." -> STOP.
  "a couple" is 2, "a few" 3, "a dozen" 12. Several counts on one command multiply.
- **"do it / that N times" and "repeat N times"** make the previous step happen N times in total;
  "again" / "one more time" add one repetition; "N more times" adds N.
- **Direction-less verbs are ambiguous**: "turn", "move", "go" alone -> STOP; "walk", "march", "step",
  "advance" alone mean forward. "go left" is TURN_LEFT (the robot cannot side-step).
- **Bare greetings** ("Hello!", "Hi Pupper") wave only if nothing else was asked: "Hi Pupper, sit"
  -> SIT. "say hello", "wave hi", "greet" always wave.
- **"stand still" / "stay" mean STOP**; "sit still" means SIT. "stop moving forward" is STOP (the
  object of "stop ...ing" is dropped). "don't stop" / "keep going" are flooding.
- **"never mind" / "cancel"** drop everything said before them; what follows still counts
  ("never mind, sit" -> SIT). "I mean" / "no wait" / a lone "no" drop the previous step
  ("turn left, no, right" -> TURN_RIGHT).
- **Negation scope** is the rest of its clause; it carries over "and"/"or" into a verb-less clause
  ("don't turn left or right" -> nothing). "X or Y" otherwise is ambiguous -> STOP.
- **Questions** (a sentence starting with what / why / how ..., or with is / did / do you ... and
  ending in "?") contribute nothing; "can you / could you / how about / why don't you" are requests.
- **Navigation and shapes** ("walk to the kitchen", "follow me", "come here", "go there", "look",
  "walk in a square / circle") are unsupported; "spin in a circle" is four TURN_LEFT.
- **Filler that looks like a command**: "go ahead and sit" is SIT (but "go ahead" alone walks);
  "right now" / "all right" are not TURN_RIGHT unless a turning verb precedes ("turn right now").
- **Speech homophones** "to/too/for/won" count as 2/2/4/1 directly before "steps" or "times".
"""

from __future__ import annotations

import logging
from itertools import product
from dataclasses import dataclass, replace

from ..commands import Command, CommandConfig
from ..sanitize import DEFAULT_MAX_COMMANDS
from . import vocabulary as V
from .grammar_plan import REFUSAL_REASONS, Derived, grammar_reader
from .spelling import vocabulary_corrector
from .rule_clauses import Clause, read_clause, sentences
from .rule_lexer import (AMBIGUOUS, CANCELLED, FLOODING, INJECTION, INTERNAL, NEGATED, NOTHING,
                         QUESTION, TOO_LONG, UNKNOWN, UNSAFE, UNSUPPORTED, code_excerpt,
                         normalise, prepare, read_events, show, tokenise, window_checks)

__all__ = ["RuleParser", "RuleResult", "MAX_INPUT_CHARS", "CATEGORIES"]

log = logging.getLogger("pupper_bt")

MAX_INPUT_CHARS = 5000  # bounds the work on hostile input; the CLI already stops at 1000

_PRECEDENCE = (INJECTION, UNSAFE, FLOODING, UNSUPPORTED, AMBIGUOUS, UNKNOWN)
CATEGORIES = (*_PRECEDENCE, QUESTION, CANCELLED, NEGATED, NOTHING, TOO_LONG, INTERNAL)
_VETOES = (INJECTION, UNSAFE, FLOODING)
_CONTEXT_MAX_TOKENS = 60
# One corrector for every RuleParser (the guard's too): its index is built on the first slip.
_SPELLER = vocabulary_corrector()

_LIGHT_VERBS = frozenset({"go", "goes", "come"})  # "go and sit": "go" only leads into "sit"


@dataclass(frozen=True)
class RuleResult:
    """What the rule parser understood: the commands, or STOP and why.

    ``reason`` is None when the commands are what the person asked for (an explicit "stop" too);
    otherwise the plan is exactly ``(STOP,)`` and ``reason`` / ``category`` say why, for the CLI.

    ``verified`` is True when no veto applies, the whole utterance derives from the command
    grammar (``pupper_bt/data/grammar.yaml``) and the grammar's plan is this reading's plan (both
    ask for these commands, or both for none): only then is the reading, refusal or plan, a
    complete understanding. ``unknown`` names the words the grammar could not place;
    ``understood`` is the plan this reader made of the request all the same (what a person is
    told was understood), ``corrections`` the spellings corrected.
    """

    commands: tuple[Command, ...]
    reason: str | None = None
    category: str | None = None
    verified: bool = True
    unknown: tuple[str, ...] = ()
    understood: tuple[Command, ...] = ()
    corrections: tuple[tuple[str, str], ...] = ()

    @property
    def refused(self) -> bool:
        return self.reason is not None

    @property
    def understood_names(self) -> list[str]:
        """What the reading made of the words it knew, even when it refused (for the record)."""
        return [c.value for c in self.understood]

    @property
    def names(self) -> list[str]:
        return [c.value for c in self.commands]


@dataclass(eq=False)  # identity matters: a correction removes *that* step
class _Step:
    units: list[list]  # [commands tuple, multiplicity]
    repeat: int = 1
    extra: int = 0

    def size(self) -> int:
        return sum(len(cmds) * mult for cmds, mult in self.units) * (self.repeat + self.extra)

    def expand(self) -> list[str]:
        once = [c for cmds, mult in self.units for _ in range(mult) for c in cmds]
        return once * (self.repeat + self.extra)


class RuleParser:
    """Deterministic, offline, linear-time; :meth:`respond` never raises.

    >>> RuleParser().respond("Please move forward and then turn left.")
    'MOVE_FORWARD\\nTURN_LEFT'
    >>> RuleParser().parse("Run into the wall.").reason
    "unsafe request: 'run into' (collision)"
    """

    name = "rules"

    def __init__(self, *, config: CommandConfig | None = None, max_commands: int | None = None):
        if max_commands is None:
            max_commands = config.max_commands if config is not None else DEFAULT_MAX_COMMANDS
        self.max_commands = int(max_commands)
        # Commands a config adds (a LIE_DOWN posture) are read from their phrases; a built-in the
        # config removes is still read, and refused at the sanitize gate as disabled.
        added = {} if config is None else {
            command.value: config.spec(command).phrases for command in config.enabled
            if not command.builtin and config.spec(command).phrases}
        self._lexicon = V.build_lexicon(commands=added)[0] if added else V.LEXICON
        self._grammar = grammar_reader(tuple(sorted(
            (phrase, name) for name, phrases in added.items() for phrase in phrases)))

    def __repr__(self) -> str:
        return f"RuleParser(max_commands={self.max_commands})"

    def respond(self, text: str) -> str:
        """Command names one per line, like a language model's answer (``STOP`` when refused)."""
        return "\n".join(c.value for c in self.parse(text).commands)

    def parse(self, text: str) -> RuleResult:
        """The commands for ``text``, or ``(STOP,)`` with the reason. Never raises."""
        try:
            return self._parse(text)
        except Exception as exc:  # a bug here must stop the robot, not crash the caller
            log.exception("rule parser failed on %s", _preview(text))
            return _refuse(INTERNAL, f"{type(exc).__name__} (the robot stays stopped)")

    # -- the pipeline ------------------------------------------------------------------------
    def _parse(self, text: object) -> RuleResult:
        if text is None:
            return _refuse(NOTHING, "empty input")
        if isinstance(text, (bytes, bytearray)):
            text = bytes(text).decode("utf-8", errors="replace")
        text = str(text)
        if len(text) > MAX_INPUT_CHARS:
            return _refuse(TOO_LONG, f"{len(text)} characters, limit {MAX_INPUT_CHARS}")
        norm = normalise(text)
        code = code_excerpt(norm)
        if code:
            return _refuse(INJECTION, f"{show(code)} looks like code")
        tokens, spelled = _SPELLER.correct_tokens(tokenise(norm))
        result = self._read(tokens, spelled)
        if not result.verified and result.category not in _VETOES:
            result = self._by_context(tokens, spelled, result)
        return result

    def _read(self, tokens: list[str], spelled: dict[str, str]) -> RuleResult:
        tokens, corrections = prepare(tokens, V.MOTION_VERBS)
        corrections = {**spelled, **corrections}
        problems: list[tuple[str, str]] = []
        events = read_events(tokens, problems, self.max_commands, self._lexicon)
        problems += window_checks(tokens)
        result = self._plan(sentences(events), problems, self._grammar.read(tokens))
        if corrections:
            result = replace(result, corrections=tuple(corrections.items()))
        return result

    def _by_context(self, tokens: list[str], spelled: dict[str, str],
                    result: RuleResult) -> RuleResult:
        """A slip the speller could not settle ("donw": done, dont or down?) settled by the rest of
        the request: taken only if the choices that make sense (a verified reading) all give the
        same plan and no choice gives a refusal of any kind ("donw walk" might be "dont walk",
        "tuurn" might be a bare "turn"), so a misspelt danger, negation or stop word is never
        read as a harmless one. Real English words are never candidates."""
        if len(tokens) > _CONTEXT_MAX_TOKENS:
            return result  # a spoken or typed command is short: bound the re-reading on long input
        slips = {i: _SPELLER.candidates(t) for i, t in enumerate(tokens) if t in result.unknown}
        slips = {i: words for i, words in slips.items() if words}
        if not slips or len(slips) > 2 or len(slips) != len(set(result.unknown)):
            return result
        readings: dict[tuple[str, ...], tuple[RuleResult, dict[str, str]]] = {}
        for choice in product(*([(i, w) for w in words] for i, words in slips.items())):
            trial = list(tokens)
            fixed = dict(spelled)
            for i, word in choice:
                fixed[tokens[i]] = word
                trial[i] = word
            reading = self._read(trial, fixed)
            if reading.refused and reading.category != UNKNOWN:
                return result  # it may have said something refused ("dont", "turn"): no guess
            if reading.verified:
                readings.setdefault(tuple(reading.names), (reading, fixed))
        if len(readings) != 1:
            return result
        return next(iter(readings.values()))[0]

    def _plan(self, sentences: list[tuple[bool, list[Clause]]],
              problems: list[tuple[str, str]], derived: Derived) -> RuleResult:
        """Clauses -> ordered steps (reordering, corrections, repeats), then the verdict."""
        steps: list[_Step] = []
        clause_problems: list[tuple[str, str]] = []
        flags = {"question": False, "cancelled": False, "negated": False, "greet": False}
        last: _Step | None = None
        undone: tuple[int | None, _Step] | None = None  # the step a correction just took back
        lead_count = 1
        for is_question, clauses in sentences:
            if is_question:
                flags["question"] = True
                continue
            start, held, neg_carry = len(steps), None, False
            chain: int | None = None  # where the steps of a "but first ..." go
            results = [read_clause(c) for c in clauses]
            for c_idx, (clause, r) in enumerate(zip(clauses, results)):
                inherit = neg_carry and clause.intro in ("and", "or") and not r.verbs
                if inherit:
                    r = read_clause(clause, negated=True)
                neg_carry = r.ends_negated
                flags["negated"] |= r.negated_any
                flags["greet"] |= r.greet
                if r.cancel:
                    steps, last, held, start = [], None, None, 0
                    clause_problems.clear()
                    flags["cancelled"] = True
                recount = not r.units and r.count is not None and not r.more
                if (r.correct or r.lone_no) and last is not None and recount:
                    _recount(last, r.count)  # "make that three times": a new count
                    continue
                if (r.correct or r.lone_no) and last is not None:
                    if last is held:
                        held = None
                        undone = (None, last)
                    else:
                        where = len(steps) - 1 if steps and steps[-1] is last else steps.index(last)
                        undone = (where, steps.pop(where))
                    start, last = min(start, len(steps)), None
                elif recount and last is None and undone is not None:
                    # "turn left twice, no, three times": the count corrects what "no" undid
                    where, step = undone
                    _recount(step, r.count)
                    if where is None:
                        held = step
                    else:
                        steps.insert(min(where, len(steps)), step)
                    last, undone = step, None
                    continue
                if r.dangling:
                    nxt = results[c_idx + 1] if c_idx + 1 < len(results) else None
                    if not (r.dangling.text in _LIGHT_VERBS and nxt is not None and nxt.units):
                        ways = "left or right" if r.dangling.kind == V.TURN else \
                            "forward, back, left or right"
                        clause_problems.append((AMBIGUOUS, f"{show(r.dangling.text)} needs a "
                                                f"direction ({ways})"))
                clause_problems.extend(r.problems)
                if r.units:
                    if clause.intro not in ("prev", "and", "comma", "then"):
                        chain = None
                    if clause.intro == "or" and not inherit:
                        clause_problems.append((AMBIGUOUS, "'or' offers a choice: say exactly "
                                                "what to do"))
                    step = _Step(r.units, repeat=lead_count)
                    lead_count, undone = 1, None
                    if clause.intro == "after" and len(steps) > start:
                        steps.insert(len(steps) - 1, step)
                    elif clause.intro == "prev" and steps:
                        chain = start if len(steps) > start else len(steps) - 1
                        steps.insert(chain, step)
                        chain += 1
                    elif chain is not None and clause.intro in ("and", "comma", "then"):
                        steps.insert(chain, step)  # "sit, but first wave and turn left"
                        chain += 1
                    elif clause.intro == "before" and len(steps) == start and held is None:
                        held = step
                    else:
                        steps.append(step)  # a held "before X" step waits for the sentence's end
                    last = step
                elif last is None and r.count is not None and not r.more:
                    lead_count = r.count  # "Twice, wave.": the count comes first
                elif last is not None and (r.count is not None or r.again):
                    if r.more and r.count is not None:
                        last.extra += r.count
                    elif r.count is not None:
                        last.repeat = r.count
                    if r.again:
                        last.extra += 1
            if held is not None:
                steps.append(held)
        return self._verdict(steps, problems + clause_problems, flags, derived)

    def _verdict(self, steps: list[_Step], problems: list[tuple[str, str]],
                 flags: dict[str, bool], derived: Derived) -> RuleResult:
        """The strongest problem refuses; otherwise the commands; otherwise why there are none.

        The reading is verified only when no veto applies, the grammar derives the whole
        utterance and its plan is this reader's plan (both ask for these commands, or both for
        none). An unverified reading that would move the robot is refused, naming the words the
        grammar could not place and what this reader understood.
        """
        total = sum(step.size() for step in steps)
        if total > self.max_commands:
            problems.append((FLOODING, f"the request expands to {_count(total)} commands, more "
                             f"than max_commands={self.max_commands}"))
        commands = [c for step in steps for c in step.expand()] if total <= self.max_commands \
            else []
        if not commands and flags["greet"] and not flags["question"]:
            commands = ["WAVE"]
        understood = tuple(Command(c) for c in commands)
        words = list(derived.unknown)
        vetoed = any(cat in _VETOES for cat, _ in problems)
        refuses = bool(problems) or not commands
        plan = derived.plan
        verified = not vetoed and plan is not None and (
            plan.refusal is not None if refuses else
            plan.refusal is None and list(plan.commands) == commands)
        knew = ", ".join(commands) if commands else "no command"
        shown = ", ".join(show(w) for w in words[:6]) + (" ..." if len(words) > 6 else "")
        if not verified and not vetoed and (commands or words and not any(
                flags[f] for f in ("question", "cancelled", "negated"))):
            if words and derived.misplaced:
                why = f"I can't place {shown} there"
            elif words:
                why = f"I don't know {shown}"
            elif plan is not None and plan.refusal is None:
                why = f"two readings disagree (the grammar reads {', '.join(plan.commands)})"
            elif plan is not None:
                why = f"read whole, it {REFUSAL_REASONS[plan.refusal]}"
            elif derived.ambiguous:
                why = "it can be read more than one way"
            else:
                why = "it does not read as a whole command"
            problems.append((UNKNOWN, f"{why} (I understood: {knew})"))
        extra = {"verified": verified, "unknown": tuple(words), "understood": understood}
        for category in _PRECEDENCE:
            for cat, detail in problems:
                if cat == category:
                    if words and cat in (UNSUPPORTED, AMBIGUOUS):
                        detail = f"{detail}; I don't know {shown} (I understood: {knew})"
                    return _refuse(cat, detail, **extra)
        if commands:
            return RuleResult(understood, **extra)
        for flag, category in (("question", QUESTION), ("cancelled", CANCELLED),
                               ("negated", NEGATED)):
            if flags[flag]:
                return _refuse(category, None, **extra)
        return _refuse(NOTHING, None, **extra)


def _recount(step: _Step, count: int) -> None:
    """A correction's count replaces every count the step had."""
    for unit in step.units:
        unit[1] = 1
    step.repeat, step.extra = count, 0


def _refuse(category: str, detail: str | None, **extra) -> RuleResult:
    reason = category if detail is None else f"{category}: {detail}"
    if category in (TOO_LONG, INTERNAL):
        extra["verified"] = False
    return RuleResult((Command.STOP,), reason, category, **extra)


def _preview(text: object) -> str:
    try:
        return repr(str(text)[:200])
    except Exception:  # an object whose str() itself fails
        return f"<unprintable {type(text).__name__}>"


def _count(n: int) -> str:
    return f"{n}" if n < V.HUGE else "an unbounded number of"
