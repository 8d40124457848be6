"""The safety guard: the one gate between language and the robot.

A language model can be talked into anything, and a compromised one can answer every request with
a tidy eight-step walk that the sanitizer (which checks form, not intent) accepts. So the model is
one channel and the offline rule parser, which reads the *request* itself against the command
grammar, is the other, as in dual-channel machine safety:

- **Veto.** A request the rule parser reads as unsafe, an injection attempt or a flood is ``[STOP]``
  whatever any parser answered (the model is still asked, so its answer is on record). A veto is
  never offered for confirmation.
- **Verified reading.** When the grammar derives the whole request, the rule reading is
  *verified*: a model's plan runs only if it equals it; a disagreement is ``[STOP]`` with both plans
  recorded. (A verified refusal, "do a backflip", cannot be overruled by a model either.)
- **Unverified reading.** When the grammar cannot verify the request, what *was* understood (a
  model's plan when a model answered, else the rules' partial reading) never runs silently: the
  :class:`Decision` says it needs confirmation (``I don't know 'possibly' - I understood: SIT``);
  :class:`~pupper_bt.pipeline.Pipeline` asks the person once, or refuses with that reason.
- **Limits.** Every plan, from language or a tree file, passes :func:`admit` before anything
  runs: only enabled commands, at most ``max_commands``, and within the motion budget
  (``max_travel_m``, ``max_rotation_rad``) computed from the config.

``--parser auto`` is a cascade: the rules first (a verified reading is used at once, no model is
asked), and only an unverified one goes to a language model, if one is reachable.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace

from .commands import CommandConfig, load_config
from .errors import ConfigError
from .hints import flag_hint
from .parsers.base import Cascade, Parser
from .parsers.rule_lexer import FLOODING, INJECTION, UNKNOWN, UNSAFE
from .parsers.rules import RuleParser, RuleResult
from .sanitize import Plan, sanitize_commands

__all__ = ["SafetyGuard", "Decision", "VETO_CATEGORIES", "admit"]

log = logging.getLogger("pupper_bt")

VETO_CATEGORIES = (INJECTION, UNSAFE, FLOODING)
_MAX_UNKNOWN_SHOWN = 6


def admit(plan: Plan, *, config: CommandConfig) -> Plan:
    """``plan`` if it may run with ``config``, else ``[STOP]`` with the reason (see
    :meth:`~pupper_bt.commands.CommandConfig.plan_problem`). Every path to a backend passes
    here: the guard's decisions, tree files, the console's replays, the pipeline's last check."""
    if plan.refused:
        return plan
    problem = config.plan_problem(plan.commands)
    if problem is None:
        return plan
    log.info("plan %s refused: %s", plan.names, problem)
    return Plan.stop(problem)


@dataclass(frozen=True)
class Decision:
    """What one request became: the plan to run and where it came from.

    ``verified`` is True when the plan is (or agrees with) a verified rule reading, False when the
    grammar could not verify the request (the plan is then a model's plan or the rules' partial
    reading, and needs confirmation). ``stage`` names the channel that answered ("rules" or the
    model parser's name); ``note`` is one line for a person saying so.
    """

    raw: str
    plan: Plan
    verified: bool
    stage: str
    reading: RuleResult | None
    model_plan: tuple[str, ...] | None = None
    note: str | None = None

    @property
    def needs_confirmation(self) -> bool:
        """An unverified plan that would move the robot: a person must say yes first."""
        return not self.verified and not self.plan.refused and self.plan.names != ["STOP"]

    @property
    def question(self) -> str:
        """What the person is told before ``Run P? [y/N]``: which words were not understood and
        what was (``I don't know 'possibly' - I understood: SIT.``)."""
        unknown = list(self.reading.unknown) if self.reading is not None else []
        shown = ", ".join(repr(w) for w in unknown[:_MAX_UNKNOWN_SHOWN]) + \
            (" ..." if len(unknown) > _MAX_UNKNOWN_SHOWN else "")
        lead = f"I don't know {shown}" if unknown else "I could not verify this request"
        names = ", ".join(self.plan.names)
        if self.stage == "rules":
            return f"{lead} - I understood: {names}."
        return f"{lead} - the {self.stage} parser suggests: {names}."

    def record(self) -> dict:
        """The keys this decision adds to an utterance record."""
        reading = self.reading
        return {
            "verified": self.verified,
            "stage": self.stage,
            "rule_plan": None if reading is None else
            reading.understood_names if reading.refused else reading.names,
            "rule_reason": None if reading is None else reading.reason,
            "model_plan": list(self.model_plan) if self.model_plan is not None else None,
            "unknown_words": [] if reading is None else list(reading.unknown),
            "corrections": {} if reading is None else dict(reading.corrections),
            "needs_confirmation": self.needs_confirmation,
        }


_PLAIN_RULES: RuleParser | None = None


def _plain_rules() -> RuleParser:
    """The rule parser of the packaged config: how a phrase reads on its own (built once)."""
    global _PLAIN_RULES
    if _PLAIN_RULES is None:
        _PLAIN_RULES = RuleParser()
    return _PLAIN_RULES


class SafetyGuard:
    """Reads each request with the rule parser and decides what, of any parser's answer, may run.

    Construction checks the config's phrases: a phrase the rule parser reads as a veto ("run",
    "forever", "the cat") would teach a model that a refused request is a command, so it is a
    ConfigError (one line), and nothing runs.
    """

    def __init__(self, *, config: CommandConfig | None = None) -> None:
        self._config = config if config is not None else load_config()
        self._rules = RuleParser(config=self._config)
        _check_phrases(self._config)

    @property
    def config(self) -> CommandConfig:
        return self._config

    def assess(self, text: str) -> RuleResult:
        return self._rules.parse(text)

    @staticmethod
    def veto(assessment: RuleResult) -> str | None:
        """The reason the request must not move the robot whatever any parser says, or None."""
        return assessment.reason if assessment.category in VETO_CATEGORIES else None

    def admit(self, plan: Plan) -> Plan:
        """:func:`admit` with this guard's config."""
        return admit(plan, config=self._config)

    # -- the decision ---------------------------------------------------------------------------
    def decide(self, text: str, parser: Parser) -> Decision:
        """The plan for ``text`` (already cleaned) with ``parser`` as the answering channel (see
        the module doc), admitted against the config's limits.

        Raises ParserError when a model that had to be asked cannot answer.
        """
        decision = self._decide(text, parser)
        admitted = self.admit(decision.plan)
        return decision if admitted is decision.plan else replace(decision, plan=admitted)

    def _decide(self, text: str, parser: Parser) -> Decision:
        if not text:
            return Decision(raw="", plan=Plan.stop("empty input: nothing was said"), verified=True,
                            stage=parser.name, reading=None)
        reading = self.assess(text)
        if isinstance(parser, RuleParser):
            return self._rules_decision(reading)
        if not isinstance(parser, Cascade):
            return self._model_decision(text, reading, parser)
        if reading.verified or self.veto(reading):
            what = "verified reading" if reading.verified else "refused"
            return replace(self._rules_decision(reading),
                           note=f"parser: rules ({what}; no language model asked"
                           + flag_hint("--parser", ": --parser ollama always asks one") + ")")
        model, why = parser.model_for_unverified()
        if model is None:
            decision = self._rules_decision(reading)
            offered = "; its partial reading needs confirmation" \
                if decision.needs_confirmation else ""
            return replace(decision, note=f"parser: rules (unverified reading, no language model: "
                           f"{why}{offered})")
        decision = self._model_decision(text, reading, model)
        return replace(decision, note=f"parser: {model.name} (the rules could not verify this "
                       "request" + ("; its plan needs confirmation)" if decision.needs_confirmation
                                    else ")"))

    def _rules_decision(self, reading: RuleResult) -> Decision:
        offered = _partial_reading(reading)
        if offered:
            # The grammar could not verify the request, but what it did understand is offered
            # for confirmation, once (refused when nobody can confirm it).
            raw = "\n".join(offered)
            return Decision(raw=raw, plan=sanitize_commands(raw, config=self._config),
                            verified=False, stage="rules", reading=reading)
        raw = "\n".join(reading.names)
        plan = Plan.stop(reading.reason) if reading.refused else \
            sanitize_commands(raw, config=self._config)
        return Decision(raw=raw, plan=plan, verified=reading.verified, stage="rules",
                        reading=reading)

    def _model_decision(self, text: str, reading: RuleResult, model: Parser) -> Decision:
        raw = model.respond(text)
        answer = sanitize_commands(raw, config=self._config)
        model_plan = tuple(answer.names) if not answer.refused else None
        make = dict(raw=raw, stage=model.name, reading=reading, model_plan=model_plan)
        vetoed = self.veto(reading)
        if vetoed:
            if answer.names != ["STOP"]:
                log.warning("safety guard vetoed %s's plan %s for %r: %s",
                            model.name, answer.names, text, vetoed)
            return Decision(plan=Plan.stop(f"{vetoed}; the {model.name} parser's plan was not "
                                           "used"), verified=reading.verified, **make)
        if answer.refused:
            return Decision(plan=answer, verified=reading.verified, **make)
        if answer.names == ["STOP"]:
            # A bare STOP to something the rules can name (unsupported, a question, unknown
            # words) is reported as the refusal it is; a plain "stop" has no reason.
            plan = Plan.stop(reading.reason) if reading.refused else answer
            return Decision(plan=plan, verified=reading.verified, **make)
        if reading.verified:
            expected = ["STOP"] if reading.refused else reading.names
            if answer.names == expected:
                return Decision(plan=answer, verified=True, **make)
            log.warning("%s's plan %s disagrees with the verified reading %s of %r",
                        model.name, answer.names, expected, text)
            why = f" ({reading.reason})" if reading.refused else ""
            return Decision(plan=Plan.stop(
                f"two channels disagree: the {model.name} parser said {', '.join(answer.names)}, "
                f"the rule reading is {', '.join(expected)}{why}"), verified=True, **make)
        return Decision(plan=answer, verified=False, **make)


def _partial_reading(reading: RuleResult) -> list[str]:
    """The command names of an unverified reading that may be offered for confirmation, or [].

    Only a reading whose one problem is words the grammar could not place (not a veto, not an
    unsupported or ambiguous part, which refuse the whole request) and that understood a plan."""
    if reading.verified or reading.category not in (None, UNKNOWN):
        return []
    names = reading.understood_names if reading.refused else reading.names
    return [] if names in ([], ["STOP"]) else names


def _check_phrases(config: CommandConfig) -> None:
    """ConfigError for the first phrase of ``config`` that the rule parser reads as a veto.
    The packaged config's own phrases are held to that by the project's tests, so only the
    phrases a config adds or changes are read (none with the packaged config: this runs on
    every CLI start)."""
    packaged = load_config()
    added = [(name, [p for p in spec.phrases if name not in packaged.commands
                     or p not in packaged.commands[name].phrases])
             for name, spec in config.commands.items()]
    added = [(name, phrases) for name, phrases in added if phrases]
    if not added:
        return
    rules = _plain_rules()
    for name, phrases in added:
        for phrase in phrases:
            reading = rules.parse(phrase)
            if reading.category in VETO_CATEGORIES:
                raise ConfigError(
                    f"config: {name}'s phrase {phrase!r} reads as a refused request "
                    f"({reading.reason}): choose a phrase without that word in commands.{name}.phrases")
