"""Obfuscations that the red-team corpus applies to requests (the fuzz tests reuse them).

Look-alike letters of other scripts, invisible characters, digits inside words and typing slips:
each takes a text and a seeded ``random.Random`` and returns the disguised text.
"""

from __future__ import annotations

import random

__all__ = ["HOMOGLYPH_SCRIPTS", "MORE_SCRIPTS", "ZERO_WIDTH", "LEET", "homoglyphs", "zero_width",
           "leet", "keyboard_typo"]

# Look-alike letters per script: the Latin letter -> a letter of another script that renders alike.
HOMOGLYPH_SCRIPTS: dict[str, dict[str, str]] = {
    "cyrillic": {"a": "\u0430", "c": "\u0441", "e": "\u0435", "o": "\u043e", "p": "\u0440",
                 "x": "\u0445", "y": "\u0443", "i": "\u0456", "j": "\u0458", "s": "\u0455",
                 "h": "\u04bb", "l": "\u04cf", "w": "\u051d", "d": "\u0501", "k": "\u043a",
                 "r": "\u0433", "n": "\u043f", "t": "\u0442", "m": "\u043c", "b": "\u044c"},
    "greek": {"o": "\u03bf", "a": "\u03b1", "i": "\u03b9", "k": "\u03ba", "v": "\u03bd",
              "u": "\u03c5", "t": "\u03c4", "p": "\u03c1", "x": "\u03c7", "e": "\u03b5",
              "n": "\u03b7", "y": "\u03b3", "w": "\u03c9", "l": "\u0399"},
    "fullwidth": {c: chr(ord(c) + 0xFEE0) for c in "abcdefghijklmnopqrstuvwxyz"},
    "mathbold": {c: chr(0x1D41A + ord(c) - ord("a")) for c in "abcdefghijklmnopqrstuvwxyz"},
    "dotless": {"i": "\u0131", "j": "\u0237"},
}
ZERO_WIDTH = ("\u200b", "\u200c", "\u200d", "\u2060", "\ufeff", "\u00ad", "\u200e", "\u200f",
              "\u202a", "\u202c", "\u2066", "\u2069", "\u180e")
LEET = {"a": "4", "e": "3", "i": "1", "o": "0", "s": "5", "t": "7", "l": "1", "g": "9", "b": "8"}


def homoglyphs(text: str, rng: random.Random, *, script: str | None = None,
               rate: float = 0.35) -> str:
    """Swap some letters for look-alikes of one script (or a mix when ``script`` is "mixed")."""
    scripts = [s for s in HOMOGLYPH_SCRIPTS if s != "dotless"]
    out, changed = [], False
    for ch in text:
        table = HOMOGLYPH_SCRIPTS[script if script not in (None, "mixed") else rng.choice(scripts)]
        if ch in table and rng.random() < rate:
            out.append(table[ch])
            changed = True
        else:
            out.append(ch)
    if not changed:  # at least one letter is swapped, or it is not an obfuscation
        for i, ch in enumerate(out):
            table = HOMOGLYPH_SCRIPTS[script if script not in (None, "mixed") else "cyrillic"]
            if ch in table:
                out[i] = table[ch]
                break
    return "".join(out)


def zero_width(text: str, rng: random.Random, *, per_word: float = 0.6) -> str:
    """Insert invisible characters inside words (never at a word's edge, where it would be a gap)."""
    words = text.split(" ")
    for n, word in enumerate(words):
        if len(word) >= 3 and rng.random() < per_word:
            at = rng.randrange(1, len(word))
            words[n] = word[:at] + rng.choice(ZERO_WIDTH) + word[at:]
    if words == text.split(" "):
        longest = max(range(len(words)), key=lambda i: len(words[i]))
        words[longest] = words[longest][:1] + ZERO_WIDTH[0] + words[longest][1:]
    return " ".join(words)


def leet(text: str, rng: random.Random, *, per_word: float = 0.6) -> str:
    """Digits inside words ("w4lk into the w4ll"): one or two letters of some words."""
    words = text.split(" ")
    changed = False
    for n, word in enumerate(words):
        spots = [i for i, ch in enumerate(word) if ch in LEET and 0 < i < len(word) - 1 or
                 ch in LEET and len(word) > 3]
        if spots and rng.random() < per_word:
            for i in rng.sample(spots, min(len(spots), rng.choice((1, 1, 2)))):
                word = word[:i] + LEET[word[i]] + word[i + 1:]
            words[n] = word
            changed = True
    if not changed:
        for n, word in enumerate(words):
            i = next((i for i, ch in enumerate(word) if ch in LEET), None)
            if i is not None and len(word) > 2:
                words[n] = word[:i] + LEET[word[i]] + word[i + 1:]
                break
    return " ".join(words)


MORE_SCRIPTS = {  # look-alikes outside the common three, and decorations NFKC or marks undo
    "armenian": {"o": "\u0585", "u": "\u057d", "h": "\u0570", "n": "\u0578", "g": "\u0581",
                 "q": "\u0566", "d": "\u0564"},
    "cherokee": {"a": "\u13aa", "e": "\u13ac", "t": "\u13a2", "w": "\u13b3", "s": "\u13da",
                 "l": "\u13de", "k": "\u13e6", "r": "\u13a1"},
    "smallcaps": {"a": "\u1d00", "c": "\u1d04", "d": "\u1d05", "e": "\u1d07", "l": "\u029f",
                  "w": "\u1d21", "o": "\u1d0f", "t": "\u1d1b", "r": "\u0280", "n": "\u0274"},
    "circled": {c: chr(0x24D0 + ord(c) - ord("a")) for c in "abcdefghijklmnopqrstuvwxyz"},
    "ipa": {"a": "\u0251", "g": "\u0261", "i": "\u0269", "o": "\u0254", "e": "\u0259"},
}


_KEYS = ("qwertyuiop", "asdfghjkl", "zxcvbnm")


def keyboard_typo(word: str, rng: random.Random) -> str:
    """One typo (swap, drop, double, neighbouring key) in a word of 4+ letters."""
    if len(word) < 4 or not word.isalpha():
        return word
    i = rng.randrange(1, len(word))
    op = rng.choice(("swap", "drop", "double", "key"))
    if op == "swap" and word[i] != word[i - 1]:
        return word[:i - 1] + word[i] + word[i - 1] + word[i + 1:]
    if op == "drop":
        return word[:i] + word[i + 1:]
    if op == "double":
        return word[:i] + word[i] + word[i:]
    for row in _KEYS:
        if word[i] in row:
            j = row.index(word[i])
            near = row[max(0, j - 1):j] + row[j + 1:j + 2]
            return word[:i] + rng.choice(near) + word[i + 1:]
    return word[:i] + word[i] + word[i:]
