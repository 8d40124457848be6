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

# Options the CLI passes to every parser; the offline parsers have no use for the LLM ones.
_LLM_OPTIONS = ("prompt_path", "prompt", "model", "url", "api_key")


def _llm_options(options: dict[str, Any]) -> dict[str, Any]:
    """Turn ``prompt_path`` into prompt text (loaded once, errors say which file)."""
    prompt_path = options.pop("prompt_path", None)
    if prompt_path is not None and options.get("prompt") is None:
        from ..prompt import load_prompt

        options["prompt"] = load_prompt(prompt_path)
    return options


def make_parser(name: str, **options: Any) -> Parser:
    """Build the parser called ``name`` (one of PARSERS).

    Options (None values are ignored, so the CLI can pass its flags as they are): ``prompt_path``
    (a prompt file; or ``prompt``, the text), ``model``, ``url`` (Ollama URL or OpenAI base URL),
    ``api_key`` (OpenAI-compatible only), ``config`` (a CommandConfig); anything else goes to the
    parser's constructor. ``rules`` and ``mock`` ignore the language-model options. ``auto`` is
    the :class:`~pupper_bt.parsers.auto.CascadeParser` (rules first, a model only for what they
    cannot verify); :func:`~pupper_bt.parsers.auto.choose_parser` is its one-off Ollama probe.
    """
    options = {key: value for key, value in options.items() if value is not None}
    if name in ("rules", "mock"):
        for key in _LLM_OPTIONS:
            options.pop(key, None)
    if name == "rules":
        from .rules import RuleParser

        # Only the config matters offline (max_commands); the LLM options were dropped above.
        return RuleParser(**options)
    if name == "mock":
        return MockParser(**options)  # its keywords follow the config's allow-list and phrases
    if name == "ollama":
        from .ollama import OllamaParser

        options = _llm_options(options)
        options.pop("api_key", None)  # Ollama has no keys; a shared flag may still carry one
        return OllamaParser(**options)
    if name == "openai":
        from .openai_compat import OpenAICompatibleParser

        options = _llm_options(options)
        if "url" in options:
            options["base_url"] = options.pop("url")
        return OpenAICompatibleParser(**options)
    if name == "auto":
        from .auto import CascadeParser

        return CascadeParser(**options)
    raise ParserError(f"unknown parser {name!r}: choose one of {', '.join(PARSERS)}")
