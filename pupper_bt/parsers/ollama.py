"""OllamaParser: a local (or lab) Ollama server as the parser, the way the lab calls it.

``/api/generate`` with exactly the lab's request (model, prompt + "\\n\\nUser: " + text +
"\\nCommands:", ``stream: false``, ``options.temperature: 0``) plus ``format``: a JSON schema
whose items are the allowed commands, so Ollama 0.5+ can only answer ``{"commands": [...]}``.
The answer is sanitized like any other: older servers ignore the schema. ``endpoint="chat"``
uses ``/api/chat`` with the prompt as the system message instead.
"""

from __future__ import annotations

import logging
import os
from typing import Any

from ..clock import Clock
from ..commands import CommandConfig, load_config
from ..errors import ParserError
from ..prompt import load_prompt, render_prompt
from ..hints import flag_hint
from .http_client import HttpJsonClient, HttpReply, check_http_url, error_text, one_line

__all__ = ["OllamaParser", "DEFAULT_OLLAMA_URL", "DEFAULT_OLLAMA_MODEL", "ollama_base_url"]

log = logging.getLogger("pupper_bt")

DEFAULT_OLLAMA_URL = "http://localhost:11434/api/generate"
DEFAULT_OLLAMA_MODEL = "llama3.2:3b"


def _setting() -> str:
    """Where the URL is set, in words the running program understands."""
    return "OLLAMA_URL" + flag_hint("--llm-url", " (or --llm-url)")


def _model_setting() -> str:
    return flag_hint("--model", "--model / ") + "OLLAMA_MODEL"

_ENDPOINTS = ("generate", "chat")


def ollama_base_url(url: str) -> str:
    """The server root of an Ollama URL: OLLAMA_URL may name /api/generate, /api/chat or the root."""
    base = check_http_url(url, setting=_setting(), example=DEFAULT_OLLAMA_URL)
    for suffix in ("/api/generate", "/api/chat", "/api/tags", "/api"):
        if base.endswith(suffix):
            return base[: -len(suffix)]
    return base


class OllamaParser:
    """Ask an Ollama model for the commands; raw answer out, ParserError when there is none.

    ``url`` and ``model`` default to the OLLAMA_URL and OLLAMA_MODEL environment variables (then
    http://localhost:11434/api/generate and llama3.2:3b). ``prompt`` is the prompt *text* (the
    packaged prompt when None). Nothing is contacted until :meth:`respond`.
    """

    name = "ollama"

    def __init__(
        self,
        *,
        url: str | None = None,
        model: str | None = None,
        prompt: str | None = None,
        config: CommandConfig | None = None,
        endpoint: str = "generate",
        connect_timeout_s: float = 2.0,
        read_timeout_s: float = 60.0,
        use_schema: bool = True,
        max_response_bytes: int = 64 * 1024,
        clock: Clock | None = None,
    ) -> None:
        if endpoint not in _ENDPOINTS:
            raise ParserError(f"unknown Ollama endpoint {endpoint!r}: use 'generate' or 'chat'")
        self.base_url = ollama_base_url(url or os.environ.get("OLLAMA_URL") or DEFAULT_OLLAMA_URL)
        self.model = (model or os.environ.get("OLLAMA_MODEL") or DEFAULT_OLLAMA_MODEL).strip()
        self.endpoint = endpoint
        self.url = f"{self.base_url}/api/{endpoint}"
        self.config = config if config is not None else load_config()
        # The prompt's command list and examples follow the config, as the schema does.
        self.prompt = render_prompt(prompt if prompt is not None else load_prompt(), self.config)
        self.use_schema = use_schema
        extra = {"clock": clock} if clock is not None else {}
        self.http = HttpJsonClient(
            service="Ollama",
            setting=_setting(),
            start_hint="start it with `ollama serve`",
            connect_timeout_s=connect_timeout_s,
            read_timeout_s=read_timeout_s,
            max_response_bytes=max_response_bytes,
            **extra,
        )

    def __repr__(self) -> str:
        return f"OllamaParser(model={self.model!r}, url={self.url!r})"

    def request_body(self, text: str) -> dict[str, Any]:
        """The JSON body sent for ``text`` (public so tests and ``--json`` users can see it)."""
        body: dict[str, Any] = {"model": self.model}
        if self.endpoint == "generate":
            body["prompt"] = self.prompt + "\n\nUser: " + text + "\nCommands:"
        else:
            body["messages"] = [
                {"role": "system", "content": self.prompt},
                {"role": "user", "content": text},
            ]
        body["stream"] = False
        body["options"] = {"temperature": 0}
        if self.use_schema:
            body["format"] = self.config.json_schema()
        return body

    def respond(self, text: str) -> str:
        """The model's raw answer to ``text`` (stripped); ParserError when there is none."""
        reply = self.http.post(self.url, self.request_body(text))
        answer = self._answer(reply)
        log.debug("ollama %s answered %r", self.model, answer[:200])
        return answer

    def _answer(self, reply: HttpReply) -> str:
        objects = reply.json_objects()
        if reply.status >= 400:
            raise self._http_error(reply, objects)
        if objects is None:
            raise self.http.fail(
                self.url,
                f"the answer is not JSON (starts {one_line(reply.text(), 60)!r})",
                f"check that {_setting()} points at an Ollama server",
            )
        parts: list[str] = []
        for obj in objects:
            message = error_text(obj) if isinstance(obj, dict) and "error" in obj else None
            if message:
                raise self._error_from_server(message)
            if not isinstance(obj, dict):
                raise self._bad_shape()
            if self.endpoint == "generate":
                piece = obj.get("response")
            else:
                message_obj = obj.get("message")
                piece = message_obj.get("content") if isinstance(message_obj, dict) else None
            if not isinstance(piece, str):
                raise self._bad_shape()
            parts.append(piece)
        answer = "".join(parts).strip()
        if not answer:
            raise self.http.fail(
                self.url,
                f"model {self.model} gave an empty answer",
                f"retry, try another model ({_model_setting()}), or check the prompt",
            )
        return answer

    def _bad_shape(self) -> ParserError:
        field = '"response"' if self.endpoint == "generate" else '"message.content"'
        return self.http.fail(
            self.url,
            f"the answer has no {field} text",
            f"check that {_setting()} points at Ollama's /api/{self.endpoint}",
        )

    def _error_from_server(self, message: str) -> ParserError:
        lowered = message.lower()
        if "not found" in lowered and ("model" in lowered or self.model.lower() in lowered):
            return self._model_missing(message)
        return self.http.fail(
            self.url, f"the server reported an error: {message}", "check the Ollama server log"
        )

    def _model_missing(self, message: str) -> ParserError:
        return self.http.fail(
            self.url,
            f"model {self.model} is not available ({message})",
            f"run `ollama pull {self.model}`, or choose a pulled model with {_model_setting()}",
        )

    def _http_error(self, reply: HttpReply, objects: list[Any] | None) -> ParserError:
        message = error_text(objects[0]) if objects else None
        shown = message or one_line(reply.text(), 80) or "(no body)"
        status = reply.status
        if status == 404 and message and "not found" in message.lower() and (
            "model" in message.lower()
        ):
            return self._model_missing(message)
        if status == 404:
            return self.http.fail(
                self.url,
                f"HTTP 404 ({shown})",
                f"check that {_setting()} points at an Ollama server (.../api/generate)",
            )
        if status == 400 and "format" in shown.lower():
            return self.http.fail(
                self.url,
                f"HTTP 400 ({shown})",
                "this Ollama cannot take a JSON schema in \"format\": upgrade to Ollama 0.5+",
            )
        if status >= 500:
            return self.http.fail(
                self.url,
                f"HTTP {status} server error ({shown})",
                "check the Ollama server log (out of memory? model still loading?) and retry",
            )
        return self.http.fail(
            self.url, f"HTTP {status} ({shown})", "check the request settings and the server log"
        )
