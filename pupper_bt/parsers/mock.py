"""The lab's mock parser: a deliberately simple keyword baseline.

It exists so the lab's comparison table has its "Mock parser output" column: it finds keywords in
the order they appear and knows nothing of negation, counting or paraphrase ("don't sit" -> SIT).
Use :class:`~pupper_bt.parsers.rules.RuleParser` for real work.
"""

from __future__ import annotations

import re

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


class MockParser:
    """Keyword spotting in order of appearance; anything unsafe-sounding or unknown -> STOP."""

    name = "mock"

    def respond(self, text: str) -> str:
        if _UNSAFE.search(text):
            return "STOP"
        hits: list[tuple[int, str]] = []
        for pattern, command in _KEYWORDS:
            for match in re.finditer(pattern, text, re.IGNORECASE):
                hits.append((match.start(), command))
        if not hits:
            return "STOP"
        return "\n".join(command for _, command in sorted(hits))
