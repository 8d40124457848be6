"""The safety guard: two channels must agree before the robot moves.

A language model can be talked into anything, and a compromised one can answer every request with
a tidy eight-step walk that the sanitizer (which checks form, not intent) accepts. So the model is
one channel and the offline rule parser, which reads the *request* itself against a closed
vocabulary, is the other, as in dual-channel machine safety:

- **Veto.** A request the rule parser reads as unsafe, an injection attempt or a flood is ``[STOP]``
  whatever any parser answered (the model is still asked, so its answer is on record).
- **Verified reading.** When every word of the request is accounted for, the rule reading is
  *verified*: a model's plan runs only if it equals it; a disagreement is ``[STOP]`` with both plans
  recorded. (A verified refusal, "do a backflip", cannot be overruled by a model either.)
- **Unverified reading.** When the request has words the vocabulary does not know, the model's
  plan is *unverified*: it never runs silently. The :class:`Decision` says it needs confirmation;
  :class:`~pupper_bt.pipeline.Pipeline` asks the person, or refuses.

The rule parser on its own never moves the robot for an unverified reading. ``--parser auto`` is a
cascade: the rules first (a verified reading is used at once, no model is asked), and only an
unverified one goes to a language model, if one is reachable.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace
from typing import Callable, Optional

from .commands import CommandConfig
from .parsers.base import Parser
from .parsers.rule_lexer import FLOODING, INJECTION, UNSAFE
from .parsers.rules import RuleParser, RuleResult
from .sanitize import Plan, sanitize_commands

__all__ = ["SafetyGuard", "Decision", "VETO_CATEGORIES"]

log = logging.getLogger("pupper_bt")

VETO_CATEGORIES = (INJECTION, UNSAFE, FLOODING)


@dataclass(frozen=True)
class Decision:
    """What one request became: the plan to run and where it came from.

    ``verified`` is True when the plan is (or agrees with) a verified rule reading, False when it
    is a model's plan for a request the rules could not verify. ``stage`` names the channel that
    answered ("rules" or the model parser's name); ``note`` is one line for a person saying so.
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


# A cascade parser (parsers/auto.py) offers the model to ask for an unverified reading, or None.
ModelChooser = Callable[[], "tuple[Optional[Parser], str]"]


class SafetyGuard:
    """Reads each request with the rule parser and decides what, of any parser's answer, may run."""

    def __init__(self, *, config: CommandConfig | None = None) -> None:
        self._rules = RuleParser(config=config)
        self._config = config  # None: the packaged commands_config.json

    def assess(self, text: str) -> RuleResult:
        return self._rules.parse(text)

    @staticmethod
    def veto(assessment: RuleResult) -> str | None:
        """The reason the request must not move the robot whatever any parser says, or None."""
        return assessment.reason if assessment.category in VETO_CATEGORIES else None

    # -- the decision ---------------------------------------------------------------------------
    def decide(self, text: str, parser: Parser) -> Decision:
        """The plan for ``text`` with ``parser`` as the answering channel (see the module doc).

        Raises ParserError when a model that had to be asked cannot answer.
        """
        reading = self.assess(text)
        if isinstance(parser, RuleParser):
            return self._rules_decision(reading)
        cascade = getattr(parser, "model_for_unverified", None)
        if not callable(cascade):
            return self._model_decision(text, reading, parser)
        if reading.verified or self.veto(reading):
            what = "verified reading" if reading.verified else "refused"
            return replace(self._rules_decision(reading),
                           note=f"parser: rules ({what}; no language model asked: --parser ollama "
                           "always asks one)")
        model, why = cascade()
        if model is None:
            return replace(self._rules_decision(reading),
                           note=f"parser: rules (unverified reading, no language model: {why})")
        decision = self._model_decision(text, reading, model)
        return replace(decision, note=f"parser: {model.name} (the rules could not verify this "
                       "request" + ("; its plan needs confirmation)" if decision.needs_confirmation
                                    else ")"))

    def _rules_decision(self, reading: RuleResult) -> Decision:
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
