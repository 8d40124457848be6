"""The closed command grammar: ``pupper_bt/data/grammar.yaml``, read and checked once.

A reading of the rule parser is *verified* only when the whole utterance derives from this grammar
(DESIGN 3.5): a word being known is not enough, its position must derive. The file is data; this
module reads it, checks it (every rule defined, every list used, no template that can match
nothing, no rule that refers to itself) and turns its templates into small trees that
:mod:`.grammar_match` compiles into one automaton.

Templates use Home Assistant's hassil syntax: ``(a|b)`` alternatives, ``[x]`` optional,
``<rule>`` an expansion rule, ``{list}`` or ``{list:slot}`` a slot filled from a list (the phrase's
value is emitted under the slot's name). Words are normalised as the rule parser normalises input
(lower case, apostrophes dropped: "don't" is ``dont``); ``,`` ``.`` ``!`` ``?`` ``;`` are tokens.

The file's sections (see the file itself for the meaning of each list and intent):

- ``forms``: a verb's gerund and past forms, added to the phrases of the lists it names.
- ``lists``: name -> list of phrases, or mapping phrase -> value (a command name, a list of
  command names, a number, or a word). A list given as ``{filled_at_load: why}`` is supplied by
  the caller: the phrases of commands a config adds, the tricks the vocabulary knows.
- ``rules``: name -> template (expansion rules).
- ``intents``: clause kind -> templates. A derived clause emits ``("kind", name)`` and its slots.
- ``utterance``: the rules ``start``, ``clause``, ``join`` and ``end``: an utterance is
  ``start clause (join clause)* end``, the one repetition the template syntax does not express.

Why not hassil itself: it matches one intent per sentence, so clauses would have to be split at
connectives first (the position-free splitting this grammar replaces), and it took 0.4 ms for one
clause on a three-intent toy grammar; a token automaton reads a whole sequence of clauses in one
linear pass (bench/bench_grammar.py).
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Mapping, Union

from .grammar_base import NUMBER_LIST, default_grammar_key, number_value

__all__ = ["FORMAT", "Grammar", "GrammarError", "Word", "Seq", "Alt", "Opt", "Ref", "Slot",
           "NUMBER_LIST", "BODY_RULE", "UTTERANCE_RULES", "load_grammar", "default_grammar",
           "default_grammar_key", "number_value",
           "parse_template", "words_of"]

FORMAT = "pupper_bt.grammar/1"
UTTERANCE_RULES = ("start", "clause", "join", "end")
BODY_RULE = "body"  # inside <clause>: any intent's template


class GrammarError(ValueError):
    """The grammar file is malformed: one line saying where and what to fix."""


@dataclass(frozen=True)
class Word:
    text: str


@dataclass(frozen=True)
class Seq:
    items: tuple["Node", ...]


@dataclass(frozen=True)
class Alt:
    options: tuple["Node", ...]


@dataclass(frozen=True)
class Opt:
    item: "Node"


@dataclass(frozen=True)
class Ref:
    name: str


@dataclass(frozen=True)
class Slot:
    list_name: str
    slot: str


Node = Union[Word, Seq, Alt, Opt, Ref, Slot]
Value = object


@dataclass(frozen=True)
class Grammar:
    """A checked grammar: lists of phrases (token tuples -> value), rules and intents as trees."""

    lists: Mapping[str, Mapping[tuple[str, ...], Value]]
    rules: Mapping[str, Node]
    intents: Mapping[str, tuple[Node, ...]]
    source: str = "<grammar>"
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    def __reduce__(self):  # pickled (pupper_bt.cache) without what was compiled from it
        return (Grammar, (self.lists, self.rules, self.intents, self.source))

    def words(self) -> frozenset[str]:
        """Every word a template or a list can place (what the grammar knows at all)."""
        found: set[str] = set()
        for phrases in self.lists.values():
            for phrase in phrases:
                found.update(phrase)
        for node in [*self.rules.values(), *(n for ns in self.intents.values() for n in ns)]:
            found.update(words_of(node))
        return frozenset(found)

    def list_values(self, name: str) -> dict[str, Value]:
        """A list as {phrase text: value}, for readers of the grammar (the vocabulary)."""
        return {" ".join(phrase): value for phrase, value in self.lists[name].items()}

    def with_lists(self, extra: Mapping[str, Mapping[str, Value]]) -> "Grammar":
        """The same grammar with caller-supplied lists (``filled_at_load``) filled in."""
        lists = dict(self.lists)
        for name, phrases in extra.items():
            if name not in lists:
                raise GrammarError(f"{self.source}: no list {name!r} to fill")
            lists[name] = {**lists[name], **_phrases(name, phrases, self.source)}
        return Grammar(lists=lists, rules=self.rules, intents=self.intents, source=self.source)


def words_of(node: Node) -> set[str]:
    if isinstance(node, Word):
        return {node.text}
    if isinstance(node, (Seq, Alt)):
        return {w for child in (node.items if isinstance(node, Seq) else node.options)
                for w in words_of(child)}
    if isinstance(node, Opt):
        return words_of(node.item)
    return set()


# -- templates ----------------------------------------------------------------------------------
_TEMPLATE_TOKEN = re.compile(r"<([a-z_][a-z0-9_]*)>|\{([a-z_][a-z0-9_]*)(?::([a-z_][a-z0-9_]*))?\}"
                             r"|([()\[\]|])|([,.!?;])|([^\s()\[\]|<>{},.!?;]+)|(\S)")


def normalise_word(word: str) -> str:
    """A template word as the rule parser's tokens have it: lower case, no apostrophes."""
    return word.casefold().replace("'", "").replace("\u2019", "")


def parse_template(text: str) -> Node:
    """A template string -> a tree; GrammarError naming the template when it is malformed."""
    tokens: list[tuple[str, str, str]] = []
    for m in _TEMPLATE_TOKEN.finditer(text):
        rule, lst, slot, op, punct, word, bad = m.groups()
        if bad is not None:
            raise GrammarError(f"template {text!r}: unexpected {bad!r}")
        if rule:
            tokens.append(("ref", rule, ""))
        elif lst:
            tokens.append(("slot", lst, slot or lst))
        elif op:
            tokens.append(("op", op, ""))
        else:
            tokens.append(("word", normalise_word(punct or word), ""))
    pos = 0

    def alternatives(closing: str | None) -> Node:
        nonlocal pos
        options: list[Node] = []
        items: list[Node] = []
        while True:
            if pos >= len(tokens):
                if closing is not None:
                    raise GrammarError(f"template {text!r}: missing {closing!r}")
                break
            kind, value, extra = tokens[pos]
            pos += 1
            if kind == "op" and value == "|":
                options.append(_seq(items, text))
                items = []
            elif kind == "op" and value in ")]":
                if value != closing:
                    raise GrammarError(f"template {text!r}: unexpected {value!r}")
                break
            elif kind == "op":
                inner = alternatives(")" if value == "(" else "]")
                items.append(inner if value == "(" else Opt(inner))
            elif kind == "ref":
                items.append(Ref(value))
            elif kind == "slot":
                items.append(Slot(value, extra))
            else:
                items.extend(Word(w) for w in value.split())
        options.append(_seq(items, text))
        return options[0] if len(options) == 1 else Alt(tuple(options))

    return alternatives(None)


def _seq(items: list[Node], text: str) -> Node:
    if not items:
        raise GrammarError(f"template {text!r}: an empty alternative (use [x] for an optional)")
    return items[0] if len(items) == 1 else Seq(tuple(items))


# -- loading ------------------------------------------------------------------------------------
def _yaml_load(text: str, source: str) -> object:
    try:
        import yaml
    except ModuleNotFoundError as exc:  # a core dependency: only a broken install lacks it
        raise GrammarError("PyYAML is missing: reinstall pupper_bt (pip install -e .)") from exc
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    try:
        return yaml.load(text, Loader=loader)  # noqa: S506 - a safe loader
    except yaml.YAMLError as exc:
        raise GrammarError(f"{source}: not valid YAML ({str(exc).splitlines()[0]})") from exc


def _phrases(name: str, spec: object, source: str) -> dict[tuple[str, ...], Value]:
    items = spec.items() if isinstance(spec, Mapping) else ((p, None) for p in spec or ())
    out: dict[tuple[str, ...], Value] = {}
    for phrase, value in items:
        if isinstance(phrase, bool):  # YAML reads a bare no / yes / on / off as a boolean
            raise GrammarError(f"{source}: list {name!r} has {phrase!r}: quote the phrase")
        if not isinstance(phrase, (str, int)) or not str(phrase).split():
            raise GrammarError(f"{source}: list {name!r} has an empty or odd phrase {phrase!r}")
        tokens = tuple(normalise_word(w) for w in re.findall(r"[^\s,.!?;]+|[,.!?;]", str(phrase)))
        if tokens in out and out[tokens] != value:
            raise GrammarError(f"{source}: list {name!r} gives {phrase!r} two values")
        out[tokens] = tuple(value) if isinstance(value, list) else value
    return out


def load_grammar(path: str | Path | None = None, *, text: str | None = None) -> Grammar:
    """Read and check a grammar file (the packaged one by default). GrammarError when malformed."""
    if text is None:
        if path is None:
            source = "pupper_bt/data/grammar.yaml"
            text = (resources.files("pupper_bt") / "data" / "grammar.yaml").read_text("utf-8")
        else:
            source = str(path)
            text = Path(path).read_text(encoding="utf-8")
    else:
        source = "<text>"
    data = _yaml_load(text, source)
    if not isinstance(data, Mapping) or data.get("format") != FORMAT:
        raise GrammarError(f"{source}: the first key must be 'format: {FORMAT}'")
    unknown = set(data) - {"format", "forms", "lists", "rules", "intents", "utterance"}
    if unknown:
        raise GrammarError(f"{source}: unknown section(s) {sorted(unknown)}")
    lists: dict[str, dict[tuple[str, ...], Value]] = {}
    for name, spec in (data.get("lists") or {}).items():
        if isinstance(spec, Mapping) and set(spec) == {"filled_at_load"}:
            lists[name] = {}
        else:
            lists[name] = _phrases(name, spec, source)
    _add_forms(lists, data.get("forms"), source)
    if NUMBER_LIST in lists:
        raise GrammarError(f"{source}: {NUMBER_LIST!r} is the built-in list of digits")
    rules = {name: _parse(t, source, f"rule {name!r}")
             for name, t in {**(data.get("rules") or {}), **(data.get("utterance") or {})}.items()}
    intents = {kind: tuple(_parse(t, source, f"intent {kind!r}") for t in _as_list(templates))
               for kind, templates in (data.get("intents") or {}).items()}
    grammar = Grammar(lists=lists, rules=rules, intents=intents, source=source)
    check(grammar, declared_lists=set(lists))
    return grammar


def _add_forms(lists: dict[str, dict[tuple[str, ...], Value]], forms: object, source: str) -> None:
    """The ``forms`` section: each phrase of the named lists that starts with a verb gets the
    verb's other forms, with the same value; a phrase a list already has keeps its own value."""
    if forms is None:
        return
    if not isinstance(forms, Mapping) or set(forms) != {"lists", "verbs"}:
        raise GrammarError(f"{source}: 'forms' must have 'lists' and 'verbs'")
    verbs = {normalise_word(str(v)): [normalise_word(str(f)) for f in fs]
             for v, fs in (forms["verbs"] or {}).items()}
    for name in forms["lists"] or ():
        if name not in lists:
            raise GrammarError(f"{source}: 'forms' names no list {name!r}")
        phrases = lists[name]
        for phrase, value in list(phrases.items()):
            for form in verbs.get(phrase[0], ()):
                phrases.setdefault((form, *phrase[1:]), value)


def _as_list(templates: object) -> list[str]:
    return [templates] if isinstance(templates, str) else list(templates or [])


def _parse(template: object, source: str, where: str) -> Node:
    if not isinstance(template, str):
        raise GrammarError(f"{source}: {where} must be a template string, not {template!r}")
    try:
        return parse_template(template)
    except GrammarError as exc:
        raise GrammarError(f"{source}: {where}: {exc}") from exc


def check(grammar: Grammar, *, declared_lists: set[str]) -> None:
    """Every rule used is defined and not recursive; every list is used and defined; no intent
    or clause can match the empty utterance (the clause loop would never end)."""
    src = grammar.source
    for name in UTTERANCE_RULES:
        if name not in grammar.rules:
            raise GrammarError(f"{src}: the utterance section must define {name!r}")
    used_lists: set[str] = set()
    used_rules: set[str] = set()

    def visit(node: Node, stack: tuple[str, ...]) -> None:
        if isinstance(node, Ref) and node.name == BODY_RULE:
            if stack[:1] != ("clause",):
                raise GrammarError(f"{src}: <{BODY_RULE}> (any intent) may be used only in <clause>")
        elif isinstance(node, Ref):
            if node.name not in grammar.rules:
                raise GrammarError(f"{src}: <{node.name}> is used but no rule defines it")
            if node.name in stack:
                raise GrammarError(f"{src}: rule <{node.name}> refers to itself "
                                   f"({' -> '.join(stack + (node.name,))})")
            used_rules.add(node.name)
            visit(grammar.rules[node.name], stack + (node.name,))
        elif isinstance(node, Slot):
            if node.list_name != NUMBER_LIST and node.list_name not in declared_lists:
                raise GrammarError(f"{src}: {{{node.list_name}}} is used but no list defines it")
            used_lists.add(node.list_name)
        elif isinstance(node, (Seq, Alt)):
            for child in node.items if isinstance(node, Seq) else node.options:
                visit(child, stack)
        elif isinstance(node, Opt):
            visit(node.item, stack)

    for name in UTTERANCE_RULES:
        visit(grammar.rules[name], (name,))
    for kind, nodes in grammar.intents.items():
        for node in nodes:
            visit(node, ())
            if nullable(node, grammar.rules):
                raise GrammarError(f"{src}: a template of intent {kind!r} can match nothing")
    if BODY_RULE in grammar.rules:
        raise GrammarError(f"{src}: <{BODY_RULE}> is reserved: it stands for any intent's template")
    if nullable(grammar.rules["clause"], {**grammar.rules, BODY_RULE: Word("x")}):
        raise GrammarError(f"{src}: <clause> can match nothing")
    unused = declared_lists - used_lists
    if unused:
        raise GrammarError(f"{src}: list(s) {sorted(unused)} are never used")
    unused_rules = set(grammar.rules) - used_rules - set(UTTERANCE_RULES)
    if unused_rules:
        raise GrammarError(f"{src}: rule(s) {sorted(unused_rules)} are never used")


def nullable(node: Node, rules: Mapping[str, Node]) -> bool:
    """True when ``node`` can match zero tokens."""
    if isinstance(node, Word) or isinstance(node, Slot):
        return False
    if isinstance(node, Opt):
        return True
    if isinstance(node, Seq):
        return all(nullable(n, rules) for n in node.items)
    if isinstance(node, Alt):
        return any(nullable(n, rules) for n in node.options)
    return nullable(rules[node.name], rules)


@functools.lru_cache(maxsize=1)
def default_grammar() -> Grammar:
    """The packaged grammar, read once per process, and read from the user's cache
    (:mod:`pupper_bt.cache`) while neither the file nor this module changes: no YAML parse then."""
    from ..cache import cached

    return cached("grammar", key=default_grammar_key(), build=load_grammar)
