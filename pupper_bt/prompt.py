"""The language-model prompt: data, loaded at run time, overridable with ``--prompt FILE``.

The packaged ``llm_prompt.txt`` holds the rules (allowed commands only, one per line, order kept,
unsafe or unknown -> STOP) and few-shot examples covering the command policy. Students tune the
prompt without touching code; whatever a prompt makes a model say still goes through
``sanitize_commands()``, so a bad prompt can make the robot refuse, never misbehave.

The prompt is a template filled from the commands config by :func:`render_prompt`, so the config
stays the one source of the command set: ``{allowed_commands}`` becomes the enabled commands, one
per line; ``{phrases}`` what people say for each (the config's ``phrases``); ``{max_commands}`` the
plan limit; and a few-shot example whose answer uses a command the config does not enable is left
out. A prompt without placeholders is used as it is (apart from that last rule).
"""

from __future__ import annotations

import re
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING

from .errors import ConfigError
from .hints import flag_hint

if TYPE_CHECKING:
    from .commands import CommandConfig

__all__ = ["load_prompt", "render_prompt", "DEFAULT_PROMPT_PATH", "MAX_PROMPT_BYTES", "PLACEHOLDERS"]

#: The placeholders :func:`render_prompt` fills in.
PLACEHOLDERS = ("{allowed_commands}", "{phrases}", "{max_commands}")
# One few-shot example: "User: ...", "Commands:", then its answer lines, up to a blank line.
_EXAMPLE = re.compile(r"^User: [^\n]*\nCommands:\n((?:[^\n]+\n?)*)", re.MULTILINE)
_NAME_WORD = re.compile(r"\b[A-Z][A-Z_]{1,31}\b")

DEFAULT_PROMPT_PATH = Path(str(resources.files("pupper_bt") / "llm_prompt.txt"))
# A prompt is a page or two of rules and examples; a larger file is the wrong file (a model, a log).
MAX_PROMPT_BYTES = 64 * 1024


def load_prompt(path: str | Path | None = None) -> str:
    """The prompt text from ``path`` (the packaged prompt when None), surrounding whitespace removed.

    Trailing whitespace is stripped because the parsers append ``"\\n\\nUser: " + text`` to it, as
    the lab does, and the examples should stay evenly spaced. Raises ConfigError (one line, saying
    what to do) when the file is missing, unreadable, not UTF-8 text, empty, or too large.
    """
    source = Path(path) if path is not None else DEFAULT_PROMPT_PATH
    try:
        size = source.stat().st_size
        if source.is_dir():
            raise ConfigError(f"prompt path {source} is a directory: give a text file"
                              + flag_hint("--prompt", " to --prompt"))
        if size > MAX_PROMPT_BYTES:
            raise ConfigError(
                f"prompt file {source} is {size} bytes (limit {MAX_PROMPT_BYTES}): "
                "is it the right file? A prompt is rules plus a few examples"
            )
        data = source.read_bytes()
    except FileNotFoundError as exc:
        raise ConfigError(f"prompt file {source} not found: check the "
                          + flag_hint("--prompt", "--prompt path", "path")) from exc
    except OSError as exc:
        raise ConfigError(f"cannot read prompt file {source}: {exc.strerror or exc}") from exc
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ConfigError(
            f"prompt file {source} is not UTF-8 text (byte {exc.start}): save it as UTF-8"
        ) from exc
    if "\x00" in text:
        raise ConfigError(f"prompt file {source} contains NUL bytes: it is not a text file")
    text = text.strip()
    if not text:
        raise ConfigError(
            f"prompt file {source} is empty: write the rules and examples"
            + flag_hint("--prompt", f", or drop --prompt to use the packaged one ({DEFAULT_PROMPT_PATH})",
                        f" (the packaged one is {DEFAULT_PROMPT_PATH})")
        )
    return text


def _phrase_lines(config: "CommandConfig", indent: str) -> list[str]:
    lines = []
    for command in config.enabled:
        phrases = config.spec(command).phrases
        if phrases:
            said = " or ".join(f'"{p}"' for p in phrases)
            lines.append(f"{indent}{said} is {command.value}")
    return lines


def render_prompt(text: str, config: "CommandConfig") -> str:
    """``text`` with its placeholders filled from ``config`` and disabled commands' examples removed.

    Idempotent: a rendered prompt renders to itself. A line holding ``{phrases}`` is replaced by one
    line per command that has phrases (indented like the placeholder), or removed when none has.
    """
    enabled = set(config.allowed)
    out: list[str] = []
    for line in text.split("\n"):
        if "{phrases}" in line:
            indent = line[: len(line) - len(line.lstrip())]
            out.extend(_phrase_lines(config, indent))
            continue
        out.append(line)
    text = "\n".join(out)
    text = text.replace("{allowed_commands}", "\n".join(config.allowed))
    text = text.replace("{max_commands}", str(config.max_commands))

    def keep(match: re.Match) -> str:
        names = set(_NAME_WORD.findall(match.group(1)))
        return match.group(0) if names <= enabled else ""

    text = _EXAMPLE.sub(keep, text)
    return re.sub(r"\n{3,}", "\n\n", text).strip()
