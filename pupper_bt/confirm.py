"""Asking a person, once, before a plan the grammar could not verify runs:
``I don't know 'possibly' - I understood: SIT. Run SIT? [y/N]`` (or the model's plan, when one answered).

Front ends pass a :class:`TerminalConfirm` as ``Pipeline(confirm=...)`` when a person is at the
terminal (the CLI and the lab's interactive scripts do so only when stdin is a TTY). The default
is no: anything but "y"/"yes", end of input, or no answer within ``timeout_s`` refuses the plan.
"""

from __future__ import annotations

import select
import sys
from typing import Any, TextIO

from .terminal import printable

__all__ = ["TerminalConfirm", "CONFIRM_TIMEOUT_S"]

CONFIRM_TIMEOUT_S = 15.0


class TerminalConfirm:
    """``confirm(turn) -> bool`` on a terminal: shows the plan, waits for y/N, defaults to no."""

    def __init__(self, *, timeout_s: float = CONFIRM_TIMEOUT_S, stdin: TextIO | None = None,
                 stderr: TextIO | None = None) -> None:
        self.timeout_s = timeout_s
        self._stdin = stdin
        self._stderr = stderr

    @staticmethod
    def available(stdin: TextIO | None = None) -> bool:
        """True when a person can answer: stdin is an interactive terminal."""
        stream = stdin if stdin is not None else sys.stdin
        try:
            return stream is not None and stream.isatty()
        except (ValueError, OSError):  # closed or detached
            return False

    def __call__(self, turn: Any) -> bool:
        stdin = self._stdin if self._stdin is not None else sys.stdin
        out = self._stderr if self._stderr is not None else sys.stderr
        names = ", ".join(turn.plan.names)
        decision = turn.decision
        question = f"{decision.question} " if decision is not None else ""
        print(printable(f"{question}Run {names}? [y/N] "), end="", file=out, flush=True)
        try:
            ready, _, _ = select.select([stdin], [], [], self.timeout_s)
        except (ValueError, OSError, TypeError):  # not a selectable stream
            ready = [stdin]
        if not ready:
            print(f"\nno answer within {self.timeout_s:g} s: not run", file=out, flush=True)
            return False
        answer = stdin.readline()
        if not answer:
            print("", file=out, flush=True)
        return answer.strip().lower() in ("y", "yes")
