"""Normalising an utterance before the rule parser reads a word of it.

Reading happens on a *skeleton* of the text, so that the same request written in a different way
reads the same, and a request disguised to slip past the vocabulary does not read as anything:

1. Unicode NFKC (full-width letters, ligatures and mathematical letters become plain letters).
2. Invisible format characters (zero-width spaces and joiners, bidi overrides, tags, variation
   selectors) are removed: inside a word they would otherwise split it.
3. Case folding.
4. Look-alike letters from other scripts (Cyrillic ``а``, Greek ``ο``, dotless ``ı`` ...) are mapped
   to the Latin letter they imitate, with Unicode's confusables table as packaged by
   ``confusable_homoglyphs`` (not a hand-made list). The table is read lazily, once, and only for
   text that has a non-ASCII letter in it.
5. Accents and other combining marks are dropped ("café" -> "cafe").

What is left is compared with the closed vocabulary. A word that still has a letter outside a-z
(another script, a symbol) or digits inside letters ("w4lk") is *unknown* (see :func:`is_plain_word`):
it is never corrected into a command, and it makes the reading unverified.
"""

from __future__ import annotations

import json
import unicodedata
from functools import lru_cache
from importlib import resources

__all__ = ["normalise", "is_plain_word", "confusable_map"]

# Format characters (Cf) are invisible by design; variation selectors and combining grapheme
# joiners are marks (Mn) that NFKC keeps but which carry no letter either.
_INVISIBLE_MARKS = frozenset({"\u034f", *map(chr, range(0xFE00, 0xFE10))})


@lru_cache(maxsize=1)
def confusable_map() -> dict[str, str]:
    """Non-ASCII letter -> the lower-case ASCII letter Unicode lists it as confusable with.

    Built from ``confusable_homoglyphs/confusables.json`` (Unicode's confusables.txt, by
    character). Only single letters that imitate a single ASCII letter are kept: anything else
    stays as it is and so stays unknown.
    """
    try:
        data = json.loads(
            resources.files("confusable_homoglyphs").joinpath("confusables.json").read_text("utf-8"))
    except (ModuleNotFoundError, FileNotFoundError, OSError, ValueError):
        # Without the table, look-alike letters stay non-Latin and so make their word unknown:
        # the reading fails closed (refused), it is never wrongly verified.
        return {}
    table: dict[str, str] = {}
    for char, homoglyphs in data.items():
        if len(char) != 1 or char.isascii() or not unicodedata.category(char).startswith("L"):
            continue
        targets = {h["c"].lower() for h in homoglyphs
                   if len(h.get("c", "")) == 1 and h["c"].isascii() and h["c"].isalpha()}
        if len(targets) == 1:
            table[char] = targets.pop()
    # Casefolded text has lower-case forms only; map them too when only the capital is listed.
    for char in list(table):
        low = char.casefold()
        if len(low) == 1 and low not in table and not low.isascii():
            table[low] = table[char]
    return table


def _strip(text: str) -> str:
    return "".join(ch for ch in text
                   if unicodedata.category(ch) != "Cf" and ch not in _INVISIBLE_MARKS)


def _once(text: str) -> str:
    text = _strip(unicodedata.normalize("NFKC", text)).casefold()
    if not text.isascii():
        table = confusable_map()
        text = "".join(table.get(ch, ch) for ch in text)
        text = unicodedata.normalize("NFKD", text)
        text = unicodedata.normalize("NFC", "".join(ch for ch in text
                                                    if not unicodedata.combining(ch)))
    return text


def normalise(text: str) -> str:
    """The skeleton the rule parser reads. Idempotent: ``normalise(normalise(t)) == normalise(t)``.

    >>> normalise("Ｔｕｒｎ Lеft\\u200b!")   # full-width letters, a Cyrillic е, a zero-width space
    'turn left!'
    """
    for _ in range(4):  # NFKC, folding and mapping can each expose work for another: to a fixpoint
        again = _once(text)
        if again == text:
            break
        text = again
    return text


def is_plain_word(token: str) -> bool:
    """True for a token of ASCII letters only: the only kind of word the vocabulary can know."""
    return token.isascii() and token.isalpha()
