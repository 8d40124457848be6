"""What the compiled grammar needs of the command grammar at run time, without its template classes.

A start that finds the automaton in the user's cache (pupper_bt/cache.py) matches with it and
never parses a template, so it should not pay for importing :mod:`.grammar` (its node classes and
the template regex): the cache key of the packaged grammar and the built-in ``{number}`` list live
here, and :mod:`.grammar` re-exports them.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["NUMBER_LIST", "number_value", "default_grammar_key"]

NUMBER_LIST = "number"  # the built-in list: a token of digits, its value the number
_MAX_NUMBER_DIGITS = 7
_GRAMMAR_MODULE = str(Path(__file__).with_name("grammar.py"))


def number_value(token: str) -> int | None:
    """A digits token as a number for the built-in ``{number}`` list (None if not one)."""
    if token.isdigit() and token.isascii() and len(token) <= _MAX_NUMBER_DIGITS:
        return int(token)
    return None


def default_grammar_key() -> tuple[bytes, ...]:
    """What the packaged grammar is derived from: the file's bytes and the source of the module
    that reads it and of this one (the key of its entry in the user's cache, and part of the key
    of what is compiled from it)."""
    from ..cache import source_bytes

    return ((resources.files("pupper_bt") / "data" / "grammar.yaml").read_bytes(),
            source_bytes(_GRAMMAR_MODULE, __file__))
