"""OpenAICompatibleParser: any server speaking ``/v1/chat/completions``.

That covers llama.cpp's server and llama-cpp-python's, vLLM, LM Studio, and instructor-provided
OpenAI-style APIs. The prompt is the system message, the utterance the user message,
``temperature: 0``, and ``response_format`` carries the same JSON schema as Ollama's ``format``
(``{"type": "json_schema", ...}``, which these servers turn into a grammar). The answer is still
sanitized: a server may ignore the schema.
"""

from __future__ import annotations

import logging
import os
from typing import Any
from urllib.parse import urlsplit

from ..clock import Clock
from ..commands import CommandConfig, load_config
from ..errors import ParserError
from ..prompt import load_prompt, render_prompt
from ..hints import flag_hint
from .http_client import HttpJsonClient, HttpReply, check_http_url, error_text, one_line

__all__ = ["OpenAICompatibleParser", "DEFAULT_OPENAI_BASE_URL", "openai_base_url"]

log = logging.getLogger("pupper_bt")

DEFAULT_OPENAI_BASE_URL = "http://localhost:8000/v1"


def _setting() -> str:
    """Where the URL is set, in words the running program understands."""
    return "OPENAI_BASE_URL" + flag_hint("--llm-url", " (or --llm-url)")


def _model_setting() -> str:
    return "OPENAI_MODEL" + flag_hint("--model", " (or --model)")

# An honest answer is at most max_commands short names; this bounds a rambling model's run time.
_MAX_TOKENS = 256


def openai_base_url(url: str) -> str:
    """The API base (ending /v1 or whatever prefix the server uses) from a base or full URL."""
    base = check_http_url(url, setting=_setting(), example=DEFAULT_OPENAI_BASE_URL)
    for suffix in ("/chat/completions", "/completions", "/models"):
        if base.endswith(suffix):
            base = base[: -len(suffix)]
            break
    if urlsplit(base).path in ("", "/"):
        base += "/v1"  # a bare host:port means the usual /v1 prefix
    return base


class OpenAICompatibleParser:
    """Ask an OpenAI-compatible chat model for the commands; raw answer out.

    ``base_url``, ``model`` and ``api_key`` default to OPENAI_BASE_URL (then
    http://localhost:8000/v1), OPENAI_MODEL and OPENAI_API_KEY. With no model named anywhere, the
    first model the server lists at ``/models`` is used (a llama.cpp server serves exactly one).
    Nothing is contacted until :meth:`respond`.
    """

    name = "openai"

    def __init__(
        self,
        *,
        base_url: str | None = None,
        model: str | None = None,
        api_key: str | None = None,
        prompt: str | None = None,
        config: CommandConfig | None = None,
        connect_timeout_s: float = 2.0,
        read_timeout_s: float = 60.0,
        use_schema: bool = True,
        max_tokens: int = _MAX_TOKENS,
        max_response_bytes: int = 64 * 1024,
        clock: Clock | None = None,
    ) -> None:
        self.base_url = openai_base_url(
            base_url or os.environ.get("OPENAI_BASE_URL") or DEFAULT_OPENAI_BASE_URL
        )
        self.url = f"{self.base_url}/chat/completions"
        self.model = (model or os.environ.get("OPENAI_MODEL") or "").strip() or None
        self._api_key = api_key or os.environ.get("OPENAI_API_KEY") or None
        self.config = config if config is not None else load_config()
        # The prompt's command list and examples follow the config, as the schema does.
        self.prompt = render_prompt(prompt if prompt is not None else load_prompt(), self.config)
        self.use_schema = use_schema
        # "json_schema" (OpenAI, vLLM, llama.cpp's llama-server) until a server refuses it, then
        # "json_object" with a "schema" key (llama-cpp-python's server).
        self.schema_style = "json_schema"
        self.max_tokens = max_tokens
        extra = {"clock": clock} if clock is not None else {}
        self.http = HttpJsonClient(
            service="OpenAI-compatible server",
            setting=_setting(),
            start_hint="start the server (e.g. `python -m llama_cpp.server --model FILE.gguf`)",
            connect_timeout_s=connect_timeout_s,
            read_timeout_s=read_timeout_s,
            max_response_bytes=max_response_bytes,
            **extra,
        )

    def __repr__(self) -> str:  # never shows the API key
        return f"OpenAICompatibleParser(model={self.model!r}, url={self.url!r})"

    def _headers(self) -> dict[str, str]:
        return {"Authorization": f"Bearer {self._api_key}"} if self._api_key else {}

    def request_body(self, text: str, *, model: str | None = None) -> dict[str, Any]:
        """The JSON body sent for ``text``."""
        body: dict[str, Any] = {
            "model": model or self.model or "",
            "messages": [
                {"role": "system", "content": self.prompt},
                {"role": "user", "content": text},
            ],
            "temperature": 0,
            "max_tokens": self.max_tokens,
            "stream": False,
        }
        if self.use_schema and self.schema_style == "json_schema":
            body["response_format"] = {
                "type": "json_schema",
                "json_schema": {
                    "name": "pupper_commands",
                    "strict": True,
                    "schema": self.config.json_schema(),
                },
            }
        elif self.use_schema:
            body["response_format"] = {"type": "json_object", "schema": self.config.json_schema()}
        return body

    def respond(self, text: str) -> str:
        """The model's raw answer to ``text`` (stripped); ParserError when there is none."""
        model = self.model or self._discover_model()
        reply = self.http.post(self.url, self.request_body(text, model=model),
                               headers=self._headers())
        if self._refused_json_schema(reply):
            # llama-cpp-python's server takes only {"type": "json_object", "schema": ...}
            # (and answers the standard form with a validation error): use that from now on.
            log.info("%s refused response_format json_schema; using json_object + schema", self.url)
            self.schema_style = "json_object"
            reply = self.http.post(self.url, self.request_body(text, model=model),
                                   headers=self._headers())
        answer = self._answer(reply, model)
        log.debug("openai-compatible %s answered %r", model, answer[:200])
        return answer

    def _refused_json_schema(self, reply: HttpReply) -> bool:
        if reply.status < 400 or not self.use_schema or self.schema_style != "json_schema":
            return False
        objects = reply.json_objects()
        message = (error_text(objects[0]) if objects else None) or reply.text()
        return "response_format" in message

    def _discover_model(self) -> str:
        """The first model the server lists; remembered, so this costs one request per parser."""
        url = f"{self.base_url}/models"
        reply = self.http.get(url, headers=self._headers())
        objects = reply.json_objects()
        if reply.status >= 400:
            raise self._http_error(reply, objects, None, url=url)
        data = objects[0].get("data") if objects and isinstance(objects[0], dict) else None
        ids = [m.get("id") for m in data or [] if isinstance(m, dict) and m.get("id")]
        if not ids:
            raise self.http.fail(
                url, "no model named and the server lists none", f"set {_model_setting()}"
            )
        self.model = str(ids[0])
        log.info("openai-compatible server at %s: using its model %s", self.base_url, self.model)
        return self.model

    def _answer(self, reply: HttpReply, model: str) -> str:
        objects = reply.json_objects()
        if reply.status >= 400:
            raise self._http_error(reply, objects, model)
        if objects is None or len(objects) != 1 or not isinstance(objects[0], dict):
            raise self.http.fail(
                self.url,
                f"the answer is not a JSON object (starts {one_line(reply.text(), 60)!r})",
                f"check that {_setting()} points at an OpenAI-compatible /v1 API",
            )
        payload = objects[0]
        if "error" in payload:
            raise self.http.fail(
                self.url,
                f"the server reported an error: {error_text(payload)}",
                "check the server log",
            )
        try:
            choice = payload["choices"][0]
            message = choice["message"]
        except (KeyError, IndexError, TypeError) as exc:
            raise self.http.fail(
                self.url,
                "the answer has no choices[0].message",
                f"check that {_setting()} points at an OpenAI-compatible /v1 API",
            ) from exc
        content = message.get("content") if isinstance(message, dict) else None
        if not content and isinstance(message, dict) and message.get("refusal"):
            content = str(message["refusal"])  # a refusal is an answer; sanitize turns it into STOP
        if not isinstance(content, str) or not content.strip():
            raise self.http.fail(
                self.url,
                f"model {model} gave an empty answer",
                f"retry, try another model ({_model_setting()}), or check the prompt",
            )
        if choice.get("finish_reason") == "length":
            log.warning("model %s hit max_tokens=%d; its answer is cut off", model, self.max_tokens)
        return content.strip()

    def _http_error(
        self, reply: HttpReply, objects: list[Any] | None, model: str | None, *, url: str | None = None
    ) -> ParserError:
        url = url or self.url
        message = error_text(objects[0]) if objects else None
        shown = message or one_line(reply.text(), 80) or "(no body)"
        status = reply.status
        if status in (401, 403):
            return self.http.fail(
                url, f"HTTP {status}: the API key was refused ({shown})",
                "set OPENAI_API_KEY" + flag_hint("--api-key", " (or --api-key)") + " to a valid key",
            )
        if status == 404 and message and "model" in message.lower():
            return self.http.fail(
                url,
                f"model {model} not found ({shown})",
                f"set {_model_setting()} to a model the server lists at {self.base_url}/models",
            )
        if status == 404:
            return self.http.fail(
                url, f"HTTP 404 ({shown})", f"check that {_setting()} ends with the API prefix, e.g. /v1"
            )
        if status == 429:
            return self.http.fail(url, f"HTTP 429 rate limited ({shown})", "wait a moment and retry")
        if status in (400, 422) and "response_format" in shown.lower():
            return self.http.fail(
                url,
                f"HTTP {status}: structured output refused ({shown})",
                "use a server that accepts response_format json_schema (llama.cpp, vLLM, OpenAI)",
            )
        if status >= 500:
            return self.http.fail(
                url, f"HTTP {status} server error ({shown})", "check the server log and retry"
            )
        return self.http.fail(
            url, f"HTTP {status} ({shown})", "check the request settings and the server log"
        )
