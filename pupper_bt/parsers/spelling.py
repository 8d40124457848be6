"""Spelling correction of single tokens onto the rule parser's command words.

A person typing fast writes "trun left" or "wlak forwrad"; the rule parser knows only its own words,
so one slip used to turn a whole request into a refusal. :class:`SpellCorrector` maps such a token
onto the one command word it most plausibly is, and otherwise leaves it alone (``None``), so the
caller can treat it as unknown. It is deliberately conservative, because a wrong correction is worse
than none: "run into the wall" must never become motion because "wall" looked like "walk", and
"trot forward fatally" must never become "trot forward finally".

The rules, in the order they are applied (:meth:`SpellCorrector.correct`):

1. A vocabulary word is returned as it is; a ``protected`` word is never corrected.
2. Only plain ASCII letters are corrected: a token with a digit or a non-Latin letter inside it
   ("w4lk", "wаlk" with a Cyrillic а) is left alone.
3. Words of 3 letters or fewer are never corrected (too many words are one edit apart), except
   onto the one 4-letter word they are with a letter dropped ("trn" -> turn).
4. A real English word that is not in the vocabulary is never corrected, however rare ("hall" is
   not "halt", "light" is not "right", "fatally" is not "finally"): a word is real if the English
   frequency dictionary that ships with symspellpy lists it at all (82,765 words; it lists no
   common typo: "teh", "forwrd", "trun", "lfet", "recieve" are all absent).
5. Otherwise the nearest vocabulary words by Damerau (optimal string alignment) distance are found
   with symspellpy, at most 1 edit away for 4-6 letters and 2 for 7 or more; a transposition
   ("trun") is one edit.
6. Exactly one nearest word: that is the answer. Several at the same distance: a finer cost that
   makes the usual typing slips cheaper than arbitrary edits (:func:`typo_cost`) may pick one, if it
   is strictly cheapest ("trun": "turn" by a swap beats "run" by a stray "t"); if several stay
   cheapest but all mean the same (``meaning``: "wavee" is wave, waved or waves, all WAVE), the
   shortest is taken; any other tie leaves the word unknown ("gack": "back" or "hack"?), and so
   does a narrow win over a word a refusal hangs on (``sensitive``: "torward" may be "toward").
   ``break_ties=False`` leaves every tie unknown.
7. The answer must be a **correction target** (:func:`correction_targets`): a command word (the
   words of command phrases, motion and turning verbs, directions, counts, step and times units,
   repetition, negation, cancelling and correcting, the connectives between clauses) or a veto
   word. A slip whose nearest word is filler, politeness, a manner or any other harmless word
   ("plese", "slowy", "realy") stays unknown: such a word changes nothing in the plan, so
   correcting toward it would let an unknown word pass silently as one that asks for nothing.

Words correct toward veto words just as toward commands ("crahs" -> "crash", "stiars" ->
"stairs", "itno" -> "into"): the caller decides what a word means, and a misspelt danger must still
refuse rather than become an unknown word that a person might be offered to confirm.

The nearest words are searched among the whole vocabulary, targets or not, so a slip of a harmless
word ("slowy") is found to be that word and left alone rather than pulled onto a command word a
little further away.

The index is built once, on first use (tens of milliseconds for the rule parser's ~1100 words,
plus reading the English dictionary once per process; bench/bench_spelling.py has the figures);
importing this module imports neither symspellpy nor the dictionary.
"""

from __future__ import annotations

import functools
import logging
import threading
from collections.abc import Iterable, Mapping
from typing import Callable, Hashable, Protocol

from .typo_cost import FIRST_SLIP, SENSITIVE_MARGIN, SLIP, neighbouring_keys, typo_cost

__all__ = ["SpellCorrector", "NearestWords", "SymSpellIndex", "typo_cost", "neighbouring_keys",
           "english_words", "correction_targets", "command_phrases",
           "vocabulary_words", "vocabulary_meanings", "vocabulary_sensitive", "vocabulary_corrector",
           "max_distance", "REAL_WORD_MIN_COUNT", "SENSITIVE_MARGIN", "SLIP", "FIRST_SLIP",
           "MIN_CORRECTED_LENGTH"]

log = logging.getLogger("pupper_bt")

MIN_CORRECTED_LENGTH = 4  # 3 letters or fewer: "sit", "set", "sat", "sir" are all real
# A word counts as real English when symspellpy's dictionary (Google Books counts over SCOWL) has
# it at least this often. 0 keeps every word, rare ones too ("froward", "waling", "fatally"), for
# correct() and candidates() alike: measured in bench/bench_spelling.py, a higher threshold corrects
# a few more typos but falsely corrects many more real words (the sweep there). Larger lists were
# measured too and rejected: english-words' GCIDE list would count 405 of our typos as words
# ("agains", "alway", "carful", "frist"), wordfreq's lists have "teh", "recieve", "rigth".
REAL_WORD_MIN_COUNT = 0
_DICTIONARY = "frequency_dictionary_en_82_765.txt"
_CACHE_LIMIT = 4096  # distinct tokens remembered per corrector; hostile input cannot grow it more


def max_distance(length: int) -> int:
    """How many edits a word of ``length`` letters may be from its correction (0: never)."""
    if length < MIN_CORRECTED_LENGTH:
        return 0
    return 1 if length <= 6 else 2


class NearestWords(Protocol):
    """A search index over a closed vocabulary (the contract :class:`SpellCorrector` uses)."""

    def nearest(self, token: str, limit: int) -> tuple[str, ...]:
        """Every word at the smallest Damerau (OSA) distance from ``token``, if that is at most
        ``limit``; empty when no word is that close."""
        ...


class SymSpellIndex:
    """:class:`NearestWords` by symspellpy's symmetric-delete index (exact OSA distances)."""

    def __init__(self, words: Iterable[str], *, limit: int = 2):
        from symspellpy import SymSpell  # lazy: only the first correction pays for the import

        self._index = SymSpell(max_dictionary_edit_distance=limit, prefix_length=7)
        for word in words:
            self._index.create_dictionary_entry(word, 1)  # equal counts: a tie is a tie

    def nearest(self, token: str, limit: int) -> tuple[str, ...]:
        from symspellpy import Verbosity

        found = self._index.lookup(token, Verbosity.CLOSEST, max_edit_distance=limit)
        return tuple(sorted(item.term for item in found))


@functools.cache
def english_words(min_count: int = REAL_WORD_MIN_COUNT) -> frozenset[str]:
    """The words that symspellpy's English dictionary has at least ``min_count`` times.

    Read once per process (the file ships inside the symspellpy wheel: 82,765 words).
    """
    from importlib import resources

    text = (resources.files("symspellpy") / _DICTIONARY).read_text(encoding="utf-8")
    fields = text.split()  # "word count" lines: words and counts alternate
    if min_count <= 0:
        return frozenset(fields[0::2])
    return frozenset(word for word, count in zip(fields[0::2], fields[1::2])
                     if count.isdigit() and int(count) >= min_count)


def vocabulary_words() -> frozenset[str]:
    """Every single word the rule parser knows: each word of every phrase in
    :data:`~pupper_bt.parsers.vocabulary.LEXICON`, the number words and every word set
    (obstacles, living things, prepositions, injection verbs ...), read from the module's
    ``__all__`` so a set added there is included without a change here."""
    from . import vocabulary as V

    words = {word for items in V.LEXICON.values() for phrase, _ in items for word in phrase}
    for name in V.__all__:
        value = getattr(V, name)
        if isinstance(value, (frozenset, set, Mapping)):
            words.update(item for item in value if isinstance(item, str))
    return frozenset(words)


def vocabulary_meanings() -> dict[str, Hashable]:
    """What each vocabulary word means on its own, for breaking ties between words that mean the
    same ("wavee": wave, waved or waves are all WAVE). A word's meaning is the set of its
    single-word phrase entries (kind and value) and the word sets it belongs to; a word that only
    appears inside longer phrases ("tight" in "sit tight") has none and is never merged."""
    from . import vocabulary as V

    meanings: dict[str, set] = {}
    for items in V.LEXICON.values():
        for phrase, entry in items:
            if len(phrase) == 1:
                meanings.setdefault(phrase[0], set()).add((entry.kind, entry.value))
    for name in V.__all__:
        value = getattr(V, name)
        if name == "LEXICON":
            continue
        if isinstance(value, Mapping):
            for word, meant in value.items():
                meanings.setdefault(word, set()).add((name, meant))
        elif isinstance(value, (frozenset, set)):
            for word in value:
                meanings.setdefault(word, set()).add((name,))
    return {word: frozenset(meant) for word, meant in meanings.items()}


# Window-check word sets of vocabulary.py: a word in one of them can make a request unsafe.
_SENSITIVE_SETS = ("COLLIDE_PREPS", "TO_PREPS", "FALL_PREPS", "ON_PREPS", "NAV_PREPS", "OBSTACLES",
                   "LIVING", "INJECT_VERBS", "RULE_NOUNS", "STOP_VERBS")


def vocabulary_sensitive() -> frozenset[str]:
    """The vocabulary words a refusal or a stop hangs on: single-word unsafe, injection, flooding,
    unsupported, negation, cancel, correction and STOP phrases; the words of longer such phrases
    that appear in no other phrase ("into" of "crash into", not "you" of "you dont have to"); and
    the words of the window checks (prepositions, obstacles, living things, injection verbs and
    nouns). A tie is never broken away from one of them on a small difference."""
    from . import vocabulary as V

    kinds = {V.UNSAFE, V.INJECT, V.UNBOUNDED, V.VAGUE, V.UNSUPPORTED, V.NEG, V.CANCEL, V.CORRECT}
    phrases = [(phrase, entry.kind in kinds or (entry.kind == V.ACT and entry.value == ("STOP",)))
               for items in V.LEXICON.values() for phrase, entry in items]
    elsewhere = {word for phrase, sensitive in phrases if not sensitive for word in phrase}
    words = {word for phrase, sensitive in phrases if sensitive for word in phrase
             if len(phrase) == 1 or word not in elsewhere}
    for name in _SENSITIVE_SETS:
        words.update(getattr(V, name))
    return frozenset(words)


# Phrase kinds of vocabulary.py whose words a slip may be corrected to: what the robot is asked to
# do and how often, the words that take a request back or join its clauses, and every veto (with
# tricks and measures, which refuse too). Politeness (POLITE), filler (SKIP) and question words are
# not: a slip of them stays unknown.
_TARGET_KINDS = ("ACT", "GREET", "MOVE", "TURN", "DIR", "NUM", "STEP", "TIMES", "AGAIN", "MORE",
                 "REF", "NEG", "CANCEL", "CORRECT", "BOUND", "UNSAFE", "INJECT", "UNBOUNDED",
                 "VAGUE", "UNSUPPORTED", "MEASURE")
# Word sets of vocabulary.py whose words are veto words in a window check ("into ... wall",
# "steps down", "never ... halt"): a misspelt one must still refuse.
_TARGET_SETS = (*_SENSITIVE_SETS, "CLIMB_WORDS", "PAUSE_WORDS")  # not CARE_WORDS: manners


def correction_targets(*, extra: Iterable[str] = ()) -> frozenset[str]:
    """The words a slip may be corrected to: the one place that says what a command word is.

    Every word of a one-word phrase of a command or veto kind (:data:`_TARGET_KINDS`: "turn",
    "left", "twice", "again", "then", "dont", "crash", "forever"), the words of longer such phrases
    that are not harmless on their own ("seat" of "take a seat", not "a" or "your"), the number words
    and the words of the veto window sets ("into", "wall", "cat", "down" of "steps down"). Never a
    word that is only politeness, filler or a manner ("please", "um", "slowly"). ``extra`` adds
    command words defined elsewhere (a grammar's terminals, a config command's phrases).
    """
    from . import vocabulary as V

    kinds = {getattr(V, name) for name in _TARGET_KINDS}
    words: set[str] = set(V.NUMBER_WORDS)
    for items in V.LEXICON.values():
        for phrase, entry in items:
            if entry.kind not in kinds:
                continue
            words.update(phrase if len(phrase) == 1 else
                         (word for word in phrase if word not in V.HARMLESS))
    for name in _TARGET_SETS:
        words.update(getattr(V, name))
    words.update(word for word in extra if word)
    return frozenset(words)


def command_phrases() -> tuple[tuple[str, ...], ...]:
    """The phrases of several words of the same kinds as :func:`correction_targets`: a slip of a
    harmless word inside one of them ("get on yoru feet", "ttake a seat") completes a command."""
    from . import vocabulary as V

    kinds = {getattr(V, name) for name in _TARGET_KINDS}
    return tuple(phrase for items in V.LEXICON.values() for phrase, entry in items
                 if len(phrase) > 1 and entry.kind in kinds)


def vocabulary_corrector(*, extra: Iterable[str] = (), protected: Iterable[str] = (),
                         targets: Iterable[str] | None = None) -> SpellCorrector:
    """The corrector for the rule parser: its vocabulary (plus ``extra`` known words, such as the
    filler it ignores), with meanings for ties and its sensitive words, correcting only toward
    ``targets`` (default :func:`correction_targets`). Cheap: the index is built on the first
    correction."""
    from ..cache import cached, source_bytes
    from . import vocabulary as V

    # The word sets, from the user's cache while the vocabulary and this module stay the same.
    words, meanings, sensitive, default_targets, phrases = cached(
        "speller", key=(*V.cache_key(), source_bytes(__file__)), build=lambda: (
            vocabulary_words(), vocabulary_meanings(), vocabulary_sensitive(),
            correction_targets(), command_phrases()))
    return SpellCorrector(words | frozenset(extra), protected=protected, meaning=meanings,
                          sensitive=sensitive, phrases=phrases,
                          targets=default_targets if targets is None else targets)


class SpellCorrector:
    """Corrects single tokens onto a closed vocabulary, conservatively (rules in the module doc).

    ``known``: the vocabulary (lower-case words). ``protected``: words never corrected although not
    in the vocabulary (names, the robot's name). ``real_words``: the real English words never
    corrected (default: :func:`english_words`, loaded on first use). ``index``: builds the
    :class:`NearestWords` search over the vocabulary (default :class:`SymSpellIndex`).
    ``break_ties``: choose among words at the same edit distance: the one :func:`typo_cost` makes
    strictly cheapest or, failing that, the shortest of the cheapest if all of them have the same
    ``meaning`` (a word -> anything comparable; words it lacks mean only themselves; see
    :func:`vocabulary_meanings`). A tie is never broken *away* from a ``sensitive`` word (one a
    refusal or a stop hangs on) unless the winner is cheaper by :data:`SENSITIVE_MARGIN`:
    "torward" stays unknown rather than become "forward" over "toward" (as in "toward the cat").

    ``targets``: the only words a token is corrected to on its own (default: every ``known``
    word); a token whose best correction is another known word stays unknown (rule 7 of the
    module doc), unless :meth:`correct_tokens` finds it completes one of the command ``phrases``
    (word tuples) there: "get on yoru feet".

    Construction only stores the word sets; the index is built on the first call (or by
    :meth:`warm`), once, thread-safely. Results are cached per token.

    >>> corrector = SpellCorrector(["turn", "left", "walk", "run"])
    >>> corrector.correct_tokens(["trun", "lfet", "and", "wlak"])
    (['turn', 'left', 'and', 'walk'], {'trun': 'turn', 'lfet': 'left', 'wlak': 'walk'})
    """

    def __init__(
        self,
        known: Iterable[str],
        *,
        protected: Iterable[str] = (),
        real_words: Iterable[str] | None = None,
        index: Callable[[frozenset[str]], NearestWords] = SymSpellIndex,
        break_ties: bool = True,
        meaning: Mapping[str, Hashable] | None = None,
        sensitive: Iterable[str] = (),
        targets: Iterable[str] | None = None,
        phrases: Iterable[tuple[str, ...]] = (),
    ):
        self.known = frozenset(known)
        self.targets = self.known if targets is None else frozenset(targets) & self.known
        self._phrases: dict[str, list[tuple[str, ...]]] = {}
        for phrase in phrases:
            for word in set(phrase) - self.targets:
                self._phrases.setdefault(word, []).append(tuple(phrase))
        self.protected = frozenset(protected) - self.known
        self._real = None if real_words is None else frozenset(real_words)
        self._make_index = index
        self.break_ties = bool(break_ties)
        self._meaning = dict(meaning or {})
        self.sensitive = frozenset(sensitive)
        self._index: NearestWords | None = None
        self._lock = threading.Lock()
        self._cache: dict[str, str | None] = {}

    def __repr__(self) -> str:
        return (f"SpellCorrector({len(self.known)} words, {len(self.targets)} targets, "
                f"{len(self.protected)} protected, break_ties={self.break_ties})")

    def warm(self) -> SpellCorrector:
        """Build the index and load the English word list now instead of on the first call."""
        self._ready()
        return self

    def correct(self, token: str) -> str | None:
        """The vocabulary word ``token`` is (itself if known), or None: leave it unknown."""
        if token in self.known:
            return token
        result = self._nearest_known(token)
        return result if result in self.targets else None

    def correct_tokens(self, tokens: Iterable[str]) -> tuple[list[str], dict[str, str]]:
        """Tokens with every correctable word corrected, and ``{typed: corrected}`` for each change
        (what the record's ``corrections`` shows). Punctuation, numbers and words left unknown are
        passed through unchanged."""
        out: list[str] = list(tokens)
        corrections: dict[str, str] = {}
        for i, token in enumerate(out):
            if token in self.known:
                continue
            fixed = self._nearest_known(token) if isinstance(token, str) else None
            if fixed is not None and (fixed in self.targets or self._completes(out, i, fixed)):
                corrections[token] = fixed
                out[i] = fixed
        return out, corrections

    def _completes(self, tokens: list[str], i: int, word: str) -> bool:
        """True when ``word`` at ``i`` completes one of the command ``phrases`` around it: "yoru"
        is "your" in "get on yoru feet", not in "yoru turn"."""
        for phrase in self._phrases.get(word, ()):
            for k, item in enumerate(phrase):
                start = i - k
                if item == word and start >= 0 and len(tokens) - start >= len(phrase) and all(
                        t == p or j == i for j, (t, p) in
                        enumerate(zip(tokens[start:start + len(phrase)], phrase), start)):
                    return True
        return False

    def candidates(self, token: str) -> tuple[str, ...]:
        """The correction targets a slip of ``token`` could be, when :meth:`correct` cannot choose
        (a tie): every word at the nearest distance within the limits, 3-letter tokens included
        (one letter dropped from a word of 4 or more). Empty for a known word, a real English word
        of any frequency, anything but plain lower-case letters, and when one of the nearest words
        is not a target (the slip may be of a harmless word): the caller may pick one by context."""
        if not isinstance(token, str) or token in self.known or token in self.protected:
            return ()
        if not (token.isascii() and token.isalpha() and token.islower()):
            return ()
        if len(token) < MIN_CORRECTED_LENGTH - 1:
            return ()
        index, real = self._ready()
        if token in real:
            return ()  # a real word means itself, however rare ("fatally" is not "finally")
        near = index.nearest(token, max(1, max_distance(len(token))))
        if len(token) < MIN_CORRECTED_LENGTH:
            near = tuple(word for word in near if len(word) > len(token))
        if any(word not in self.targets for word in near):
            return ()  # "plese": perhaps "please", which no plan hangs on: never guessed
        return near

    # -- internals -----------------------------------------------------------------------------
    def _ready(self) -> tuple[NearestWords, frozenset[str]]:
        if self._index is None:
            with self._lock:
                if self._real is None:
                    self._real = english_words()
                if self._index is None:
                    self._index = self._make_index(self.known)
                    log.debug("spelling index built over %d words", len(self.known))
        return self._index, self._real  # type: ignore[return-value]

    def _nearest_known(self, token: str) -> str | None:
        """The known word ``token`` is a slip of (rules 1-6), target or not; cached."""
        try:
            return self._cache[token]
        except KeyError:
            pass
        result = self._correct(token)
        if len(self._cache) >= _CACHE_LIMIT:
            self._cache.clear()
        self._cache[token] = result
        return result

    def _correct(self, token: str) -> str | None:
        if not isinstance(token, str) or token in self.protected:
            return None
        if not (token.isascii() and token.isalpha() and token.islower()):
            return None  # digits inside, another script, or not normalised: never guess
        limit = max_distance(len(token))
        dropped = len(token) == MIN_CORRECTED_LENGTH - 1  # "trn", "lft": a 4-letter word less one
        if limit == 0 and not dropped:
            return None
        index, real = self._ready()
        if token in real:
            return None  # a real word we do not know: unknown, never turned into one we do
        if dropped:
            # Only the one 4-letter word this is with one letter left out, starting as it does
            # (3 letters are too close to too many words for anything looser).
            near = index.nearest(token, 1)
            candidates = [word for word in near
                          if len(word) == MIN_CORRECTED_LENGTH and word[0] == token[0]]
            if len(candidates) != 1:
                return None
            cost = typo_cost(token, candidates[0])
            rivals = [typo_cost(token, word) for word in near
                      if word in self.sensitive and word != candidates[0]]
            return None if rivals and min(rivals) - cost < SENSITIVE_MARGIN - 1e-9 \
                else candidates[0]
        candidates = index.nearest(token, limit)
        if len(candidates) == 1:
            return candidates[0]
        if len(candidates) < 2 or not self.break_ties:
            return None
        costs = {word: typo_cost(token, word) for word in candidates}
        best = min(costs.values())
        cheapest = [word for word in candidates if costs[word] < best + 1e-9]
        meaning = self._meaning_of
        if len({meaning(word) for word in cheapest}) > 1:
            return None
        winner = min(cheapest, key=lambda word: (len(word), word))
        if winner not in self.sensitive:
            rivals = [costs[word] for word in candidates
                      if word in self.sensitive and meaning(word) != meaning(winner)]
            if rivals and min(rivals) - best < SENSITIVE_MARGIN - 1e-9:
                return None  # it may have been the word a refusal hangs on: leave it unknown
        return winner

    def _meaning_of(self, word: str) -> Hashable:
        return self._meaning.get(word, ("only", word))
