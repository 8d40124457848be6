"""The language-model prompt: data, loaded at run time, overridable with ``--prompt FILE``.

The packaged ``llm_prompt.txt`` holds the rules (allowed commands only, one per line, order kept,
unsafe or unknown -> STOP) and few-shot examples covering the command policy. Students tune the
prompt without touching code; whatever a prompt makes a model say still goes through
``sanitize_commands()``, so a bad prompt can make the robot refuse, never misbehave.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from .errors import ConfigError

__all__ = ["load_prompt", "DEFAULT_PROMPT_PATH", "MAX_PROMPT_BYTES"]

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
            raise ConfigError(f"prompt path {source} is a directory: give a text file to --prompt")
        if size > MAX_PROMPT_BYTES:
            raise ConfigError(
                f"prompt file {source} is {size} bytes (limit {MAX_PROMPT_BYTES}): "
                "is it the right file? A prompt is rules plus a few examples"
            )
        data = source.read_bytes()
    except FileNotFoundError as exc:
        raise ConfigError(f"prompt file {source} not found: check the --prompt path") from exc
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
            f"prompt file {source} is empty: write the rules and examples, or drop --prompt "
            f"to use the packaged one ({DEFAULT_PROMPT_PATH})"
        )
    return text
