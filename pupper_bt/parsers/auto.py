"""The CLI's default parser, ``--parser auto``: a cascade, the offline rule parser first.

:class:`CascadeParser` answers with the rule parser; a reading it verifies (every word known) is
used at once, in about 0.1 ms, and no model is asked. Only a request the rules cannot verify goes
to a language model, and only if one answers right now: Ollama, found by :func:`choose_parser`'s
probe. That model's plan is then *unverified*, so it is confirmed by a person or refused (see
:mod:`pupper_bt.guard`); with no model the rules' refusal stands, with its explanation.

The probe is one ``GET /api/tags`` on the OLLAMA_URL host with a short connect timeout, so a
machine with no Ollama falls back in well under a second. A server that answers but lacks the
model also falls back (with the ``ollama pull`` to run), rather than failing on the first request.
"""

from __future__ import annotations

import logging
from typing import Any, Callable

from ..errors import ParserError
from .base import Parser
from ..hints import flag_hint
from .http_client import HttpJsonClient

__all__ = ["CascadeParser", "choose_parser", "probe_ollama", "PROBE_CONNECT_TIMEOUT_S", "PROBE_READ_TIMEOUT_S"]

log = logging.getLogger("pupper_bt")

PROBE_CONNECT_TIMEOUT_S = 0.5
# A local Ollama answers /api/tags in milliseconds, but a loaded machine (or a Pi running the
# robot) can take a second or two to schedule it; too short a wait silently drops to the rules.
PROBE_READ_TIMEOUT_S = 3.0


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


def probe_ollama(
    *,
    probe_connect_timeout_s: float = PROBE_CONNECT_TIMEOUT_S,
    probe_read_timeout_s: float = PROBE_READ_TIMEOUT_S,
    **options: Any,
) -> tuple[Parser | None, str]:
    """(the Ollama parser if it answers with the model now, else None; one line on what was found).

    ``options`` are :func:`~pupper_bt.parsers.make_parser`'s. Bad options (an unreadable prompt
    file, a malformed URL) raise as they would for ``--parser ollama``.
    """
    from . import make_parser

    ollama = make_parser("ollama", **options)
    tags_url = f"{ollama.base_url}/api/tags"
    probe = HttpJsonClient(
        service="Ollama",
        setting="OLLAMA_URL" + flag_hint("--llm-url", " (or --llm-url)"),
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
    if names is None:
        log.info("auto: no Ollama at %s (%s)", tags_url, why)
        return None, (f"no Ollama at {ollama.base_url}: {why}; for a language model start "
                      "`ollama serve` or set OLLAMA_URL")
    if not _has_model(names, ollama.model):
        log.info("auto: Ollama at %s lacks %s", ollama.base_url, ollama.model)
        return None, (f"Ollama at {ollama.base_url} has no model {ollama.model}: run "
                      f"`ollama pull {ollama.model}` or pick one with "
                      + flag_hint("--model", "--model", "OLLAMA_MODEL"))
    return ollama, f"{ollama.model} at {ollama.url}"


def choose_parser(**options: Any) -> tuple[Parser, str]:
    """(parser, one line for stderr saying which was chosen and how to change it): Ollama if
    :func:`probe_ollama` finds it, else the rule parser. Options as for :func:`probe_ollama`."""
    from . import make_parser

    ollama, found = probe_ollama(**options)
    if ollama is None:
        for key in ("probe_connect_timeout_s", "probe_read_timeout_s"):
            options.pop(key, None)
        return make_parser("rules", **options), "parser: rules (offline; " + found + ")" + \
            flag_hint("--parser", "; --parser rules skips this check")
    return ollama, f"parser: ollama ({found})" + flag_hint("--parser",
                                                             "; use --parser rules to run offline")


class CascadeParser:
    """Rules first; a language model only for what the rules cannot verify (see the module doc).

    Construction checks the options (a bad prompt file or URL is reported at once) but touches no
    network: the probe runs on the first unverified request, once, and its answer is kept.
    """

    name = "auto"

    def __init__(
        self,
        *,
        probe_connect_timeout_s: float = PROBE_CONNECT_TIMEOUT_S,
        probe_read_timeout_s: float = PROBE_READ_TIMEOUT_S,
        prepare_model: Callable[[Parser], Parser] | None = None,
        **options: Any,
    ) -> None:
        from . import make_parser

        self._options = options
        self._prepare = prepare_model  # e.g. the CLI's total deadline and progress line
        self._probe = (probe_connect_timeout_s, probe_read_timeout_s)
        self.rules = make_parser("rules", **options)
        make_parser("ollama", **options)  # a user's mistake in the options is reported now
        self._chosen: tuple[Parser | None, str] | None = None

    def __repr__(self) -> str:
        return f"CascadeParser(rules={self.rules!r})"

    def respond(self, text: str) -> str:
        """The rule parser's answer (what a caller that ignores the cascade gets)."""
        return self.rules.respond(text)

    def model_for_unverified(self) -> tuple[Parser | None, str]:
        """(the language model to ask, or None; one line saying why), probing once."""
        if self._chosen is None:
            model, found = probe_ollama(probe_connect_timeout_s=self._probe[0],
                                        probe_read_timeout_s=self._probe[1], **self._options)
            if model is not None and self._prepare is not None:
                model = self._prepare(model)
            self._chosen = (model, found)
        return self._chosen
