"""Placeholder until the LLM parsers land (issue 3): auto always picks the rule parser."""

from __future__ import annotations

from typing import Any

from .base import Parser
from .rules import RuleParser

__all__ = ["choose_parser"]


def choose_parser(**options: Any) -> tuple[Parser, str]:
    """(parser, one line for stderr saying which was chosen and how to change it)."""
    return RuleParser(), "parser: rules (offline); use --parser ollama to require a language model"
