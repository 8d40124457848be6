"""Hints that name a flag only when the running program has it.

A library message (a dead server, a slow model, an unreadable prompt) is printed by whichever
program is running: the CLI, a lab script, the console, the evaluation. Each has its own flags, so
"or use --parser rules" is true in one and false in another. A program declares its flags once,
when it has parsed its arguments (:func:`accept_flags`); a library message names a flag only
through :func:`flag_hint`, which gives the flag's words when the running program accepts that
flag, and otherwise the words for everyone (an environment variable, or nothing). Used from
Python, no program has declared flags, so no flag is named. ``tests/test_hints.py`` checks every
other message names only flags its programs accept.
"""

from __future__ import annotations

import argparse

__all__ = ["accept_flags", "flag_hint", "accepted_flags"]

_accepted: frozenset[str] = frozenset()


def accept_flags(parser: argparse.ArgumentParser) -> None:
    """Declare the running program's flags: those ``parser`` accepts (call once, at start-up)."""
    global _accepted
    _accepted = frozenset(option for action in parser._actions for option in action.option_strings)


def accepted_flags() -> frozenset[str]:
    """The flags the running program declared (empty when none did)."""
    return _accepted


def flag_hint(flag: str, text: str, otherwise: str = "") -> str:
    """``text`` (which names ``flag``) if the running program accepts ``flag``, else ``otherwise``."""
    return text if flag in _accepted else otherwise
