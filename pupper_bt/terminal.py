"""Text from outside, made safe to print on a terminal.

Model answers, server error bodies, transcripts, file names and the user's own input can carry
control characters. Printed raw, ESC starts an escape sequence (colours, cursor moves, a fake
prompt, an OSC title or hyperlink), BEL rings, ``\\r`` overwrites the line before it, and bidi
overrides (U+202E) reorder what the person reads. :func:`printable` shows every such character as
a visible escape (``\\x1b``, ``\\u202e``) instead, so what is on screen is what was received.
:func:`error_line` is the CLI's one-line error: escaped, whitespace squeezed, at most ~200 chars.
"""

from __future__ import annotations

import logging
import unicodedata

__all__ = ["printable", "error_line", "EscapingFormatter", "ERROR_LINE_CHARS"]

ERROR_LINE_CHARS = 200

# Cc: C0/C1 controls and DEL; Cf: format characters (bidi embeddings/overrides/isolates, zero-width
# characters, soft hyphen...); Cs: lone surrogates (undecodable bytes); Zl/Zp: line and paragraph
# separators, which some terminals treat as line breaks.
_UNSAFE_CATEGORIES = frozenset({"Cc", "Cf", "Cs", "Zl", "Zp"})


def _escape(char: str) -> str:
    code = ord(char)
    if code <= 0xFF:
        return f"\\x{code:02x}"
    if code <= 0xFFFF:
        return f"\\u{code:04x}"
    return f"\\U{code:08x}"


def printable(text: object, *, keep_newlines: bool = False) -> str:
    """``text`` with every control, format and separator character written as an escape.

    ``keep_newlines`` keeps ``\\n`` (for multi-line output the CLI itself composed, like the
    tree drawing); tabs are kept as they cannot move the cursor backwards. Everything else that
    is not a visible character, ``\\r`` included, is escaped. A backslash stays as it is.
    """
    text = str(text)
    if text.isprintable():  # fast path: Cc, Cf, Cs, Zl and Zp are all "not printable"
        return text
    out = []
    for char in text:
        if char == "\n" and keep_newlines or char == "\t":
            out.append(char)
        elif unicodedata.category(char) in _UNSAFE_CATEGORIES:
            out.append(_escape(char))
        else:
            out.append(char)
    return "".join(out)


def error_line(text: object, limit: int = ERROR_LINE_CHARS) -> str:
    """One line of at most ``limit`` characters: escaped, whitespace squeezed, cut with "..."."""
    flat = " ".join(printable(" ".join(str(text).split())).split())
    return flat if len(flat) <= limit else flat[: limit - 3] + "..."


class EscapingFormatter(logging.Formatter):
    """A logging formatter whose lines carry no terminal control characters (messages quote
    servers and files too)."""

    def format(self, record: logging.LogRecord) -> str:
        return printable(super().format(record), keep_newlines=True)
