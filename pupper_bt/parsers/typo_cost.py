"""The finer cost that breaks ties between correction candidates (:mod:`.spelling`).

Two vocabulary words at the same edit distance from a typed token are told apart by how a fast
typist slips: two adjacent letters swapped, a letter dropped, a letter doubled, a neighbouring
QWERTY key struck instead are cheaper than arbitrary edits.
"""

from __future__ import annotations

import functools

__all__ = ["typo_cost", "neighbouring_keys", "SLIP", "FIRST_SLIP", "SENSITIVE_MARGIN"]

_ROWS = ("qwertyuiop", "asdfghjkl", "zxcvbnm")
_KEY_AT = {ch: (row, col) for row, keys in enumerate(_ROWS) for col, ch in enumerate(keys)}
SLIP = 0.75  # one of the four usual typing slips; any other edit costs 1
FIRST_SLIP = 0.9  # the same slip at the first letter, where people seldom slip
# How much cheaper a word must be to win a tie against a sensitive word: a slip against an
# arbitrary edit ("trun": turn 0.75, run 1.0), not a first-letter slip against a stray letter.
SENSITIVE_MARGIN = 1.0 - SLIP


@functools.cache
def neighbouring_keys(ch: str) -> frozenset[str]:
    """The keys that touch ``ch`` on a QWERTY keyboard (empty for anything but a-z). Rows are
    staggered: row r's key c touches c-1 and c+1 beside it, c and c+1 in the row above, and c-1
    and c in the row below ("f": d g r t c v)."""
    if ch not in _KEY_AT:
        return frozenset()
    row, col = _KEY_AT[ch]
    spots = ((row, col - 1), (row, col + 1), (row - 1, col), (row - 1, col + 1),
             (row + 1, col - 1), (row + 1, col))
    return frozenset(_ROWS[r][c] for r, c in spots if 0 <= r < 3 and 0 <= c < len(_ROWS[r]))


def _neighbours(a: str, b: str) -> bool:
    return b in neighbouring_keys(a)


def typo_cost(typed: str, word: str) -> float:
    """How far ``typed`` is from ``word`` if the usual typing slips are cheaper than other edits.

    Optimal-string-alignment distance in which the four slips of a fast typist cost :data:`SLIP`:
    two adjacent letters swapped, a letter dropped, a letter doubled, a neighbouring key struck
    instead. Any other edit costs 1. A dropped or mistyped first letter costs :data:`FIRST_SLIP`
    (people seldom get the first letter of a word wrong) and a stray one 1. Used only to choose
    among vocabulary words at the same edit distance: "trun" is "turn" (a swap, 0.75) rather than
    "run" (a stray first letter, 1.0); "sitt" is "sit" (a doubled key) rather than "sits" (t is
    nowhere near s); "qave" is "wave" (q touches w, 0.9) rather than "have" (1.0).
    """
    n, m = len(typed), len(word)
    d = [[0.0] * (m + 1) for _ in range(n + 1)]
    for i in range(1, n + 1):
        d[i][0] = d[i - 1][0] + _extra_cost(typed, i - 1)
    for j in range(1, m + 1):
        d[0][j] = d[0][j - 1] + _drop_cost(j - 1)
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            t, w = typed[i - 1], word[j - 1]
            if t == w:
                sub = 0.0
            else:
                sub = (SLIP if j > 1 else FIRST_SLIP) if _neighbours(t, w) else 1.0
            best = min(d[i - 1][j - 1] + sub,                     # match or substitution
                       d[i - 1][j] + _extra_cost(typed, i - 1),   # an extra typed letter
                       d[i][j - 1] + _drop_cost(j - 1))           # a dropped letter
            if i > 1 and j > 1 and t == word[j - 2] and typed[i - 2] == w and t != w:
                best = min(best, d[i - 2][j - 2] + SLIP)          # two adjacent letters swapped
            d[i][j] = best
    return d[n][m]


def _drop_cost(j: int) -> float:
    """The cost of the word's letter ``j`` missing from what was typed."""
    return SLIP if j > 0 else FIRST_SLIP


def _extra_cost(typed: str, i: int) -> float:
    """The cost of ``typed[i]`` being a stray letter: cheap if it doubles the letter before it (a
    key struck twice); a first letter, or one from elsewhere on the keyboard, costs 1."""
    return SLIP if i > 0 and typed[i - 1] == typed[i] else 1.0
