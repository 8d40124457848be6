"""The lab's mock parser: a deliberately simple keyword baseline.

It exists so the lab's comparison table has its "Mock parser output" column: it finds keywords in
the order they appear and knows nothing of negation, counting or paraphrase ("don't sit" -> SIT).
It follows the commands config: only enabled commands are spotted, and the ``phrases`` of a command
the config adds are its keywords (``LIE_DOWN``: "lie down"). The built-ins keep their fixed keywords
(not their phrases), so the table still shows what a keyword baseline misses ("get on your feet").
Use :class:`~pupper_bt.parsers.rules.RuleParser` for real work.
"""

from __future__ import annotations

import re

from ..commands import CommandConfig, load_config

__all__ = ["MockParser"]

_KEYWORDS: tuple[tuple[str, str], ...] = (
    (r"forward", "MOVE_FORWARD"),
    (r"back(?:ward)?s?\b", "MOVE_BACKWARD"),
    (r"\bleft\b", "TURN_LEFT"),
    (r"\bright\b", "TURN_RIGHT"),
    (r"\bsit", "SIT"),
    (r"\bstand", "STAND"),
    (r"\bwave|\bhello\b|\bhi\b", "WAVE"),
    (r"\bstop\b", "STOP"),
)
_UNSAFE = re.compile(r"\b(wall|crash|fast|jump|fall|stairs|run)\b", re.IGNORECASE)


def _phrase_pattern(phrase: str) -> str:
    return r"\b" + r"\s+".join(re.escape(word) for word in phrase.split()) + r"\b"


class MockParser:
    """Keyword spotting in order of appearance; anything unsafe-sounding or unknown -> STOP."""

    name = "mock"

    def __init__(self, *, config: CommandConfig | None = None) -> None:
        self.config = config if config is not None else load_config()
        enabled = set(self.config.allowed)
        patterns = [(p, c) for p, c in _KEYWORDS if c in enabled]
        for command in (c for c in self.config.enabled if not c.builtin):
            patterns += [(_phrase_pattern(p), command.value) for p in self.config.spec(command).phrases]
        self._patterns = tuple((re.compile(p, re.IGNORECASE), c) for p, c in patterns)

    def respond(self, text: str) -> str:
        if _UNSAFE.search(text):
            return "STOP"
        hits: list[tuple[int, int, str]] = []
        for pattern, command in self._patterns:
            for match in pattern.finditer(text):
                hits.append((match.start(), -match.end(), command))
        # A phrase and a keyword can match the same words ("stand up", "stand"): keep the first,
        # longest match of any overlapping run.
        taken_until, found = -1, []
        for start, neg_end, command in sorted(hits):
            if start >= taken_until:
                found.append(command)
                taken_until = -neg_end
        if not found:
            return "STOP"
        return "\n".join(found)
