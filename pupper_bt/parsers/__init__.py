"""Parsers turn an utterance into a raw answer of command names; :func:`make_parser` builds one by name.

Every parser's answer goes through ``sanitize_commands()``; none is trusted. Network parsers are
imported lazily so the CLI starts fast.
"""

from __future__ import annotations

from typing import Any

from ..errors import ParserError
from .base import Parser
from .mock import MockParser

__all__ = ["Parser", "MockParser", "make_parser", "PARSERS"]

PARSERS = ("auto", "rules", "mock", "ollama", "openai")


def make_parser(name: str, **options: Any) -> Parser:
    """Build the parser called ``name`` (one of PARSERS); options go to its constructor."""
    if name == "rules":
        from .rules import RuleParser

        # Only the config matters offline (max_commands); model/url/prompt options are for LLMs.
        return RuleParser(config=options.get("config"))
    if name == "mock":
        return MockParser()
    raise ParserError(f"unknown parser {name!r}: choose one of {', '.join(PARSERS)}")
