"""The Parser contract: ``respond(text) -> raw str``; and the cascade's ``model_for_unverified``.

Every parser, from the offline rule parser to a remote language model, returns *raw text*, as the
lab's ``real_llm_response(user_text)`` does. Nothing a parser returns is trusted: it all goes through
the same ``sanitize_commands()``, inside the safety guard.
"""

from __future__ import annotations

from typing import Optional, Protocol, runtime_checkable

__all__ = ["Parser", "Cascade"]


@runtime_checkable
class Parser(Protocol):
    name: str

    def respond(self, text: str) -> str:
        """Answer one utterance with command names, one per line (raw, unvalidated).

        Raises ParserError (with what to do) when no answer can be had, e.g. a dead server.
        """
        ...


@runtime_checkable
class Cascade(Parser, Protocol):
    """A parser that is the rules first and a language model only for what they cannot verify
    (``--parser auto``, :class:`~pupper_bt.parsers.auto.CascadeParser`): the guard asks it which
    model, if any, to consult for an unverified reading."""

    def model_for_unverified(self) -> "tuple[Optional[Parser], str]":
        """(the language model to ask, or None; one line saying why)."""
        ...
