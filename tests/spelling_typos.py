"""Typing slips generated from words, for tests/test_spelling.py and bench/bench_spelling.py.

The four slips the robustness corpus uses: two adjacent letters swapped, a letter dropped, a letter
doubled, a letter replaced by a neighbouring QWERTY key (the keyboard of
:func:`pupper_bt.parsers.spelling.neighbouring_keys`).
"""

from __future__ import annotations

import random

from pupper_bt.parsers.spelling import MIN_CORRECTED_LENGTH, neighbouring_keys

KINDS = ("swap", "drop", "double", "key")


def single_typos(word: str) -> dict[str, set[str]]:
    """Every one-slip typo of ``word``, by kind (a typo may be listed under two kinds)."""
    out: dict[str, set[str]] = {kind: set() for kind in KINDS}
    for i, ch in enumerate(word):
        if i + 1 < len(word) and ch != word[i + 1]:
            out["swap"].add(word[:i] + word[i + 1] + ch + word[i + 2:])
        out["drop"].add(word[:i] + word[i + 1:])
        out["double"].add(word[:i] + ch + word[i:])
        out["key"].update(word[:i] + key + word[i + 1:] for key in neighbouring_keys(ch))
    return out


def correctable(vocab) -> list[str]:
    """The vocabulary words a typo may be corrected to a word of: 4+ plain letters."""
    return sorted(w for w in vocab if len(w) >= MIN_CORRECTED_LENGTH and w.isascii() and w.isalpha())


def typo_cases(vocab, *, kinds=KINDS) -> list[tuple[str, str, str]]:
    """(kind, typo, intended word) for every slip of every correctable word that is not itself a
    vocabulary word (those are read as what they are)."""
    vocab = frozenset(vocab)
    return [(kind, typo, word) for word in correctable(vocab)
            for kind, typos in single_typos(word).items() if kind in kinds
            for typo in sorted(typos) if typo not in vocab]


def two_slip_cases(vocab, count: int, rng: random.Random) -> list[tuple[str, str, str]]:
    """``count`` seeded two-slip typos of vocabulary words of 7+ letters (fewer if some collide
    with a vocabulary word)."""
    vocab = frozenset(vocab)
    long_words = [w for w in correctable(vocab) if len(w) >= 7]
    cases = []
    for _ in range(count):
        word = rng.choice(long_words)
        first = rng.choice(sorted(single_typos(word)[rng.choice(KINDS)]))
        second = sorted(single_typos(first)[rng.choice(KINDS)])
        typo = rng.choice(second) if second else first
        if typo not in vocab and typo != word:
            cases.append(("two slips", typo, word))
    return cases
