"""Matching tokens against the command grammar: one automaton, one linear pass.

:func:`compile_grammar` turns a :class:`~.grammar.Grammar` into a nondeterministic automaton over
normalised tokens (Thompson's construction: rules are expanded in place, a list becomes a trie
of its phrases, the utterance's clause loop is the one cycle). Edges emit ``(slot, value)`` pairs,
so an accepting path carries what the utterance said: ``("kind", "motion")``, ``("commands",
("TURN_LEFT",))``, ``("count", 2)``, ``("join", "then")``...

:meth:`Automaton.match` simulates it with a set of (state, emissions so far) pairs, so the work
is linear in the number of tokens; the step from a state on a token (through its epsilon closure)
is computed the first time it is needed and cached. A derivation is the emissions of one accepting
path; only the plainest are kept (fewest clauses, then fewest connectives), pruned per state as the
pass goes, which is exact because that cost adds up along a path. When no path survives a token,
that token is what the grammar could not place: the match records it and goes on as if it were not
there, so that every such token is named.
"""

from __future__ import annotations

import pickle
import threading
from dataclasses import dataclass
from typing import TYPE_CHECKING

from .grammar_base import NUMBER_LIST, number_value

if TYPE_CHECKING:
    from .grammar import Grammar, Node, Slot

__all__ = ["Automaton", "Match", "compile_grammar", "MAX_PATHS", "CLAUSE"]

CLAUSE = "clause"  # the emission that starts each clause (its slots follow, "kind" among them)
MAX_PATHS = 512  # live (state, emissions) pairs: more means a pathological input; fail closed
_NUMBER = "#number"  # the edge label of the built-in {number} list
# A cached automaton keeps its states in blocks of this many, each unpickled when a match first
# reaches one: a command visits a few hundred of the ~14,000 states, and unpickling them all
# was the largest single cost of a warm CLI start (bench/bench_startup.py).
_BLOCK_STATES = 16


class _NumberValue:
    """The emission value filled with the matched number at run time; compared by identity, so
    it is pickled as a reference to the one instance (a cached automaton keeps it)."""

    def __reduce__(self) -> str:
        return "_NUMBER_VALUE"


_NUMBER_VALUE = _NumberValue()

Emission = tuple[str, object]
Cost = tuple[int, int]


@dataclass(frozen=True)
class Match:
    """The result of matching a whole utterance.

    ``derivations``: the distinct emission sequences of the plainest accepting paths, those with
    the fewest clauses and then the fewest connectives ("but first" is one connective, not "but"
    and "first"; "go ahead and sit" one clause, not two); empty: the utterance does not derive.
    ``unplaced``: the tokens no path could take, in order (empty when the whole utterance was
    read). ``gave_up``: too many live paths, nothing is claimed.
    """

    derivations: tuple[tuple[Emission, ...], ...]
    unplaced: tuple[str, ...] = ()
    gave_up: bool = False

    @property
    def derives(self) -> bool:
        return bool(self.derivations) and not self.unplaced and not self.gave_up


class _Builder:
    def __init__(self, rules, lists):
        self.rules, self.lists = rules, lists
        self.eps: list[list[tuple[int, tuple[Emission, ...]]]] = []
        self.tok: list[dict[str, list[tuple[int, tuple[Emission, ...]]]]] = []

    def new(self) -> int:
        self.eps.append([])
        self.tok.append({})
        return len(self.eps) - 1

    def epsilon(self, a: int, b: int, emits: tuple[Emission, ...] = ()) -> None:
        self.eps[a].append((b, emits))

    def build(self, node: Node, start: int) -> int:
        """Add ``node`` from ``start``; return its end state."""
        # Here, not at the top: a start whose automaton comes from the user's cache never builds
        # one, and so never imports the template classes (see grammar_base.py).
        from .grammar import Alt, Opt, Ref, Seq, Slot, Word

        if isinstance(node, _Mark):
            end = self.new()
            self.epsilon(start, end, (("kind", node.kind),))
            return end
        if isinstance(node, Word):
            end = self.new()
            self.tok[start].setdefault(node.text, []).append((end, ()))
            return end
        if isinstance(node, Seq):
            for item in node.items:
                start = self.build(item, start)
            return start
        if isinstance(node, Alt):
            end = self.new()
            for option in node.options:
                begin = self.new()
                self.epsilon(start, begin)
                self.epsilon(self.build(option, begin), end)
            return end
        if isinstance(node, Opt):
            end = self.build(node.item, start)
            skip = self.new()
            self.epsilon(start, skip)
            self.epsilon(end, skip)
            return skip
        if isinstance(node, Ref):
            return self.build(self.rules[node.name], start)
        if isinstance(node, Slot):
            return self.slot(node, start)
        raise TypeError(f"not a template node: {node!r}")

    def slot(self, node: Slot, start: int) -> int:
        end = self.new()
        if node.list_name == NUMBER_LIST:
            self.tok[start].setdefault(_NUMBER, []).append((end, ((node.slot, _NUMBER_VALUE),)))
            return end
        trie: dict[tuple[int, str], int] = {}
        for phrase, value in self.lists[node.list_name].items():
            state = start
            for word in phrase:
                nxt = trie.get((state, word))
                if nxt is None:
                    nxt = trie[(state, word)] = self.new()
                    self.tok[state].setdefault(word, []).append((nxt, ()))
                state = nxt
            self.epsilon(state, end, ((node.slot, value),))
        return end


class Automaton:
    """The compiled grammar. Thread-safe; each state's closure and each (state, word) step are
    computed once, on first use."""

    def __init__(self, grammar: Grammar):
        from .grammar import BODY_RULE, Alt, Ref, Seq

        # <body> (used by <clause>) is any intent's template, marked by the intent's name.
        rules = dict(grammar.rules)
        for kind, nodes in grammar.intents.items():
            rules[f"intent:{kind}"] = Seq((_Mark(kind), Alt(nodes)))
        rules[BODY_RULE] = Alt(tuple(Ref(f"intent:{kind}") for kind in grammar.intents))
        b = _Builder(rules, grammar.lists)
        self.start = b.new()
        begin = b.build(rules["start"], self.start)
        clause_start, clause_marked = b.new(), b.new()
        b.epsilon(begin, clause_start)
        b.epsilon(clause_start, clause_marked, ((CLAUSE, None),))  # a clause starts here
        clause_end = b.build(rules["clause"], clause_marked)
        joined = b.build(rules["join"], clause_end)
        b.epsilon(joined, clause_start)
        self.final = b.build(rules["end"], clause_end)
        self._eps, self._tok = b.eps, b.tok
        self.states = len(self._eps)
        self._entries: dict[int, tuple[tuple[dict, tuple[Emission, ...], Cost], ...]] = {}
        self._steps: dict[tuple[int, str], tuple[tuple[int, tuple[Emission, ...], Cost], ...]] = {}
        self._finals: dict[int, tuple[tuple[tuple[Emission, ...], Cost], ...]] = {}
        self._blocks: list[bytes | None] = []  # states not unpickled yet (see _BLOCK_STATES)
        self._lock = threading.Lock()

    def __getstate__(self) -> dict:
        """The compiled states only (pupper_bt.cache), each block of them pickled apart so that a
        loaded automaton unpickles only the blocks a match reaches; the steps are worked out
        again on use."""
        for block in range(len(self._blocks)):
            self._unpickle(block)
        state = dict(self.__dict__, _entries={}, _steps={}, _finals={}, _eps=None, _tok=None)
        del state["_lock"]
        state["_blocks"] = [
            pickle.dumps((self._eps[i:i + _BLOCK_STATES], self._tok[i:i + _BLOCK_STATES]),
                         protocol=pickle.HIGHEST_PROTOCOL)
            for i in range(0, self.states, _BLOCK_STATES)]
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._eps, self._tok = [None] * self.states, [None] * self.states
        self._lock = threading.Lock()

    def _unpickle(self, block: int) -> None:
        with self._lock:
            data = self._blocks[block]
            if data is not None:
                eps, tok = pickle.loads(data)
                start = block * _BLOCK_STATES
                # The token edges first: a reader that sees a state's epsilon edges set finds its
                # token edges set too (each is checked apart, and an unset one waits here).
                self._tok[start:start + len(tok)] = tok
                self._eps[start:start + len(eps)] = eps
                self._blocks[block] = None

    def _epsilons(self, state: int) -> list[tuple[int, tuple[Emission, ...]]]:
        edges = self._eps[state]
        if edges is None:
            self._unpickle(state // _BLOCK_STATES)
            edges = self._eps[state]
        return edges

    def _tokens(self, state: int) -> dict[str, list[tuple[int, tuple[Emission, ...]]]]:
        edges = self._tok[state]
        if edges is None:
            self._unpickle(state // _BLOCK_STATES)
            edges = self._tok[state]
        return edges

    # -- running --------------------------------------------------------------------------------
    def _closure(self, state: int) -> list[tuple[int, tuple[Emission, ...]]]:
        found: list[tuple[int, tuple[Emission, ...]]] = []
        seen: set[tuple[int, tuple[Emission, ...]]] = set()
        stack = [(state, (), frozenset({state}))]
        while stack:
            s, emits, path = stack.pop()
            if (s, emits) in seen:
                continue
            seen.add((s, emits))
            found.append((s, emits))
            for nxt, more in self._epsilons(s):
                if nxt not in path:
                    stack.append((nxt, emits + more, path | {nxt}))
        return found

    def _closed(self, state: int) -> tuple[tuple[dict, tuple[Emission, ...], Cost], ...]:
        """The epsilon closure of ``state`` as (token edges, emissions, cost) of each state in it
        that reads a token; the accepting paths in it go to ``_finals``. Computed once per state."""
        entries = self._entries.get(state)
        if entries is None:
            found: list[tuple[dict, tuple[Emission, ...], Cost]] = []
            finals: list[tuple[tuple[Emission, ...], Cost]] = []
            for s, emits in self._closure(state):
                tokens = self._tokens(s)
                if s == self.final:
                    finals.append((emits, _cost(emits)))
                if tokens:
                    found.append((tokens, emits, _cost(emits)))
            entries = tuple(found)
            with self._lock:
                self._finals[state] = tuple(dict.fromkeys(finals))
                self._entries[state] = entries
        return entries

    def _step(self, state: int, label: str) -> tuple[tuple[int, tuple[Emission, ...], Cost], ...]:
        """The edges from ``state`` on ``label`` (through its closure), in closure order, each
        with the emissions and cost it adds. Only the label asked for is worked out (a state can
        read hundreds), and kept when the grammar has it there: an unknown word costs a lookup
        per closure state and never grows the memo."""
        edges = self._steps.get((state, label))
        if edges is None:
            merged: list[tuple[int, tuple[Emission, ...], Cost]] = []
            for tokens, emits, base in self._closed(state):
                out = tokens.get(label)
                if out:
                    # The cost adds up along a path: a word edge emits nothing and adds nothing.
                    merged.extend((nxt, emits + more, _plus(base, _cost(more)) if more else base)
                                  for nxt, more in out)
            edges = tuple(dict.fromkeys(merged))
            if edges:
                with self._lock:
                    self._steps[(state, label)] = edges
        return edges

    def match(self, tokens: list[str] | tuple[str, ...]) -> Match:
        """Every plainest derivation of ``tokens`` (see :class:`Match`), in one pass.

        Per state only the cheapest paths are kept (fewest clauses, then fewest connectives; ties
        all kept): the cost adds up along a path, so a dearer prefix can never end in a cheapest
        derivation, and the live set stays small even on long, repetitive input.
        """
        # A path's emissions are a chain of shared cells (hash-consed: equal chains are the same
        # cell), so extending one costs O(1) whatever the length of the utterance.
        cells: dict[tuple[int, tuple[Emission, ...]], int] = {}
        parent: list[int] = [-1]
        piece: list[tuple[Emission, ...]] = [()]

        def extend(cell: int, more: tuple[Emission, ...]) -> int:
            if not more:
                return cell
            key = (cell, more)
            found = cells.get(key)
            if found is None:
                found = cells[key] = len(parent)
                parent.append(cell)
                piece.append(more)
            return found

        live: dict[int, tuple[Cost, dict[int, None]]] = {self.start: ((0, 0), {0: None})}
        unplaced: list[str] = []
        for token in tokens:
            number = number_value(token)
            label = _NUMBER if number is not None else token
            nxt: dict[int, tuple[Cost, dict[int, None]]] = {}
            for state, (cost, paths) in live.items():
                for target, more, extra in self._step(state, label):
                    if number is not None:
                        more = tuple((k, number if v is _NUMBER_VALUE else v) for k, v in more)
                    total = (cost[0] + extra[0], cost[1] + extra[1])
                    held = nxt.get(target)
                    if held is None or total < held[0]:
                        nxt[target] = held = (total, {})
                    if total == held[0]:
                        held[1].update((extend(cell, more), None) for cell in paths)
            if sum(len(paths) for _, paths in nxt.values()) > MAX_PATHS:
                return Match((), tuple(unplaced), gave_up=True)
            if nxt:
                live = nxt
            else:
                unplaced.append(token)  # read on as if it were not there, to name every such word

        def emissions(cell: int) -> tuple[Emission, ...]:
            pieces = []
            while cell > 0:
                pieces.append(piece[cell])
                cell = parent[cell]
            return tuple(e for part in reversed(pieces) for e in part)

        ends: dict[tuple[Emission, ...], Cost] = {}
        for state, (cost, paths) in live.items():
            self._closed(state)
            for tail, extra in self._finals[state]:
                for cell in paths:
                    ends[emissions(cell) + tail] = (cost[0] + extra[0], cost[1] + extra[1])
        best = min(ends.values(), default=None)
        return Match(tuple(d for d, cost in ends.items() if cost == best), tuple(unplaced))


def _plus(a: Cost, b: Cost) -> Cost:
    return (a[0] + b[0], a[1] + b[1])


def _cost(emits: tuple[Emission, ...]) -> Cost:
    """(clauses, connectives) a stretch of a path adds: the plainest reading has the fewest."""
    return (sum(key == CLAUSE for key, _ in emits), sum(key == "join" for key, _ in emits))


@dataclass(frozen=True)
class _Mark:
    """An epsilon edge that emits ``("kind", name)``: where an intent's clause starts."""

    kind: str


def compile_grammar(grammar: Grammar) -> Automaton:
    """The automaton for ``grammar``, compiled once per grammar object and cached on it."""
    automaton = grammar._cache.get("automaton")
    if automaton is None:
        automaton = grammar._cache.setdefault("automaton", Automaton(grammar))
    return automaton

