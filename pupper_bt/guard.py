"""The safety guard: a veto on the *request*, whatever any parser answers.

A language model can be talked into anything, and a small one often answers "run into the wall"
with a tidy list of MOVE_FORWARDs that the sanitizer (which checks form, not intent) accepts. So
before any parser is asked, the offline rule parser reads the utterance; if it is unsafe, an
injection attempt or a flood, the plan is ``[STOP]`` and no parser is asked at all. Defence in
depth: the guard decides what may not be done, the parser what should be done, the sanitizer
that only allowed commands come out.

The same reading explains a parser's bare ``STOP`` (a backflip is "unsupported", a question is a
question), so a refusal looks the same whichever parser gave it.
"""

from __future__ import annotations

from .commands import CommandConfig
from .parsers.rule_lexer import FLOODING, INJECTION, UNSAFE
from .parsers.rules import RuleParser, RuleResult

__all__ = ["SafetyGuard", "VETO_CATEGORIES"]

VETO_CATEGORIES = (INJECTION, UNSAFE, FLOODING)


class SafetyGuard:
    """Reads each utterance once with the rule parser; vetoes the dangerous, explains the rest."""

    def __init__(self, *, config: CommandConfig | None = None) -> None:
        self._rules = RuleParser(config=config)

    def assess(self, text: str) -> RuleResult:
        return self._rules.parse(text)

    @staticmethod
    def veto(assessment: RuleResult) -> str | None:
        """The reason the request must not reach any parser, or None."""
        return assessment.reason if assessment.category in VETO_CATEGORIES else None
