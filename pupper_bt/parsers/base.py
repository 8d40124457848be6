"""The Parser contract: ``respond(text) -> raw str``.

Every parser, from the offline rule parser to a remote language model, returns *raw text*, as the
lab's ``real_llm_response(user_text)`` does. Nothing a parser returns is trusted: it all goes through
the same ``sanitize_commands()``.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

__all__ = ["Parser"]


@runtime_checkable
class Parser(Protocol):
    name: str

    def respond(self, text: str) -> str:
        """Answer one utterance with command names, one per line (raw, unvalidated).

        Raises ParserError (with what to do) when no answer can be had, e.g. a dead server.
        """
        ...
