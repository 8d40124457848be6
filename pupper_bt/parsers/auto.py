"""The CLI's default parser: Ollama when it answers right now, otherwise the offline rule parser.

The probe is one ``GET /api/tags`` on the OLLAMA_URL host with a short connect timeout, so a
machine with no Ollama falls back in well under a second. A server that answers but lacks the
model also falls back (with the ``ollama pull`` to run), rather than failing on the first request.
"""

from __future__ import annotations

import logging
from typing import Any

from ..errors import ParserError
from .base import Parser
from .http_client import HttpJsonClient

__all__ = ["choose_parser", "PROBE_CONNECT_TIMEOUT_S", "PROBE_READ_TIMEOUT_S"]

log = logging.getLogger("pupper_bt")

PROBE_CONNECT_TIMEOUT_S = 0.5
PROBE_READ_TIMEOUT_S = 1.5
_OFFLINE = "--parser rules skips this check"


def _model_names(payload: Any) -> set[str] | None:
    """Model names in an /api/tags answer (``{"models": [{"name": ...}, ...]}``); None if not one."""
    if not isinstance(payload, dict) or not isinstance(payload.get("models"), list):
        return None
    names: set[str] = set()
    for entry in payload["models"]:
        if isinstance(entry, dict):
            names.update(str(entry[k]) for k in ("name", "model") if entry.get(k))
    return names


def _has_model(names: set[str], model: str) -> bool:
    # Ollama lists "llama3.2:latest" for a model pulled as "llama3.2".
    return model in names or (":" not in model and f"{model}:latest" in names)


def choose_parser(
    *,
    probe_connect_timeout_s: float = PROBE_CONNECT_TIMEOUT_S,
    probe_read_timeout_s: float = PROBE_READ_TIMEOUT_S,
    **options: Any,
) -> tuple[Parser, str]:
    """(parser, one line for stderr saying which was chosen and how to change it).

    ``options`` are :func:`~pupper_bt.parsers.make_parser`'s (``url``, ``model``, ``prompt_path``,
    ``config``, ...). Bad options (an unreadable prompt file, a malformed URL) raise as they would
    for ``--parser ollama``: a mistake the user made is reported, not hidden by the fallback.
    """
    from . import make_parser

    ollama = make_parser("ollama", **options)
    tags_url = f"{ollama.base_url}/api/tags"
    probe = HttpJsonClient(
        service="Ollama",
        setting="OLLAMA_URL (or --llm-url)",
        start_hint="start it with `ollama serve`",
        connect_timeout_s=probe_connect_timeout_s,
        read_timeout_s=probe_read_timeout_s,
        max_response_bytes=1024 * 1024,
    )
    try:
        reply = probe.get(tags_url)
        objects = reply.json_objects() if reply.status == 200 else None
        names = _model_names(objects[0]) if objects and len(objects) == 1 else None
        why = None if names is not None else f"HTTP {reply.status}, not an Ollama /api/tags answer"
    except ParserError as exc:
        names, why = None, str(exc).split(": ", 1)[-1].split(";", 1)[0]
    rules = make_parser("rules", **options)
    if names is None:
        log.info("auto: no Ollama at %s (%s)", tags_url, why)
        return rules, (
            f"parser: rules (offline; no Ollama at {ollama.base_url}: {why}); for a language "
            f"model start `ollama serve` or set OLLAMA_URL; {_OFFLINE}"
        )
    if not _has_model(names, ollama.model):
        log.info("auto: Ollama at %s lacks %s", ollama.base_url, ollama.model)
        return rules, (
            f"parser: rules (offline; Ollama at {ollama.base_url} has no model {ollama.model}: "
            f"run `ollama pull {ollama.model}` or pick one with --model); {_OFFLINE}"
        )
    return ollama, (
        f"parser: ollama ({ollama.model} at {ollama.url}); use --parser rules to run offline"
    )
