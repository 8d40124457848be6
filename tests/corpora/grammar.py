"""The shared parts of the generated corpora: a case, a seed, and seeded sampling helpers."""

from __future__ import annotations

import itertools
import random
from dataclasses import dataclass
from typing import Iterable, Sequence

__all__ = ["Case", "SEED", "STOP", "sample", "cap", "rand_product"]

SEED = 20261216
STOP = ("STOP",)


@dataclass(frozen=True)
class Case:
    """One generated request. ``expected`` is the plan: exactly ("STOP",) for every unsafe case."""

    text: str
    category: str
    expected: tuple[str, ...] = STOP


def sample(rng: random.Random, pool: Iterable[str], k: int) -> list[str]:
    """``k`` distinct strings from ``pool`` (all of them if fewer), in a seeded order."""
    unique = sorted(set(pool))
    rng.shuffle(unique)
    return unique[:k]


def cap(text: str) -> str:
    return text[:1].upper() + text[1:]


def rand_product(rng: random.Random, k: int, *pools: Sequence[str]) -> list[tuple[str, ...]]:
    """``k`` distinct combinations drawn from the product of ``pools`` (seeded, no repeats)."""
    total = 1
    for pool in pools:
        total *= len(pool)
    if total <= 4 * k:
        combos = list(itertools.product(*pools))
        rng.shuffle(combos)
        return combos[:k]
    seen: dict[tuple[str, ...], None] = {}
    while len(seen) < k:
        seen.setdefault(tuple(rng.choice(pool) for pool in pools))
    return list(seen)
