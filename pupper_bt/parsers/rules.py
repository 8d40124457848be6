"""Placeholder: the offline rule parser is being written (see issue 2, item 9)."""

from __future__ import annotations

from .mock import MockParser

__all__ = ["RuleParser"]


class RuleParser(MockParser):
    name = "rules"
