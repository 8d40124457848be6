"""LanguageToTree: from what a person said to a behaviour tree the executive can tick.

text -> SafetyGuard.decide (the parser, sanitize_commands(), the limits) -> Plan -> build_tree() -> root.
Nothing here touches the robot: building a tree only wires behaviours to the backend object, so any
tree can be built, inspected and rendered with no robot attached.
"""

from __future__ import annotations

import logging
import unicodedata
from dataclasses import dataclass
from typing import Iterable

import py_trees

from .backends.base import Backend
from .behaviours import CommandAction, guarded
from .clock import Clock
from .commands import Command, CommandConfig, load_config
from .errors import InputError
from .guard import Decision, SafetyGuard
from .parsers.base import Parser
from .sanitize import Plan

__all__ = ["Compiled", "LanguageToTree", "build_tree", "clean_utterance", "MAX_UTTERANCE_CHARS"]

log = logging.getLogger("pupper_bt")

# A spoken or typed command is a sentence or two; anything longer is a paste accident or an attack.
MAX_UTTERANCE_CHARS = 1000


def clean_utterance(text: str | bytes, *, max_chars: int = MAX_UTTERANCE_CHARS) -> str:
    """Normalise one utterance, or raise InputError if it cannot be a command.

    Control characters become spaces, whitespace is collapsed, Unicode is NFKC-normalised (so
    full-width or ligature tricks read as plain text). Binary data and text over ``max_chars``
    are refused with a message saying what to do.
    """
    if isinstance(text, (bytes, bytearray)):
        try:
            text = bytes(text).decode("utf-8")
        except UnicodeDecodeError as exc:
            raise InputError("input is not UTF-8 text: type a short command instead") from exc
    if "\x00" in text:
        raise InputError("input looks like binary data (it contains NUL bytes): type a short command")
    if len(text) > max_chars:
        raise InputError(
            f"input is {len(text)} characters long (limit {max_chars}): say one short command"
        )
    suspicious = sum(
        unicodedata.category(ch) in ("Cc", "Cs", "Co") and ch not in "\t\n\r" or ch == "\ufffd"
        for ch in text
    )
    if suspicious > max(2, 0.2 * len(text)):
        raise InputError("input looks like binary data, not words: type a short command")
    text = unicodedata.normalize("NFKC", text)
    # Lone surrogates (from undecodable argv bytes) cannot be encoded or sent to a server.
    text = text.encode("utf-8", errors="replace").decode("utf-8")
    # Invisible format characters (zero-width space, bidi overrides) are dropped, not spaced: inside
    # a word ("tu\u200brn left and s\u200bit") a space would split it and lose half the plan.
    text = "".join("" if unicodedata.category(ch) == "Cf" else ch if ch.isprintable() else " "
                   for ch in text)
    text = " ".join(text.split())
    return text


def build_tree(
    plan: Plan | Iterable[Command | str],
    *,
    backend: Backend,
    clock: Clock,
    config: CommandConfig | None = None,
    name: str = "plan",
) -> py_trees.behaviour.Behaviour:
    """A memory Sequence of guarded command actions, one per command, in plan order."""
    config = config if config is not None else load_config()
    commands = plan.commands if isinstance(plan, Plan) else Plan.of(plan).commands
    children = []
    for index, command in enumerate(commands):
        action = CommandAction(
            command, spec=config.spec(command), backend=backend, clock=clock, index=index
        )
        guard = guarded(action, backend=backend)
        guard.name = f"{index + 1}: {command} or STOP"
        children.append(guard)
    return py_trees.composites.Sequence(name=name, memory=True, children=children)


@dataclass(frozen=True)
class Compiled:
    """Everything one utterance became: kept whole so the record of it is never lost."""

    text: str
    parser: str
    raw: str
    plan: Plan
    root: py_trees.behaviour.Behaviour


class LanguageToTree:
    """Compile text into a tree, with the parser, backend and clock passed in at construction.

    The plan is always the safety guard's decision (the veto, the two channels, the limits); a
    plan the grammar could not verify compiles to ``[STOP]`` here, since nobody can be asked: use
    :class:`~pupper_bt.pipeline.Pipeline` with ``confirm=`` to offer it to a person.

    >>> from pupper_bt import LanguageToTree, RuleParser, MockBackend, FakeClock
    >>> clock = FakeClock()
    >>> compiler = LanguageToTree(parser=RuleParser(), backend=MockBackend(clock=clock), clock=clock)
    >>> compiler.compile("turn left and sit").plan.names
    ['TURN_LEFT', 'SIT']
    """

    def __init__(
        self,
        *,
        parser: Parser,
        backend: Backend,
        clock: Clock,
        config: CommandConfig | None = None,
        guard: SafetyGuard | None = None,
    ) -> None:
        self.parser = parser
        self.backend = backend
        self.clock = clock
        self.config = config if config is not None else load_config()
        self.guard = guard if guard is not None else SafetyGuard(config=self.config)

    def decide(self, text: str) -> Decision:
        """The guard's decision for ``text``: the plan, whether it is verified, who answered.

        Raises InputError for unusable text and ParserError when a parser that had to be asked
        cannot answer; callers treat both as "the robot does not move".
        """
        decision = self.guard.decide(clean_utterance(text), self.parser)
        if decision.plan.refused:
            log.info("plan refused (%s): %r -> %r", decision.plan.reason, text, decision.raw[:200])
        return decision

    def plan(self, text: str) -> tuple[str, Plan]:
        """(raw answer of the channel that answered, the plan that may run without asking)."""
        decision = self.decide(text)
        if decision.needs_confirmation:
            return decision.raw, Plan.stop(f"{decision.question[:-1]}; not run: nobody could "
                                           "confirm it (a Pipeline with confirm= can ask)")
        return decision.raw, decision.plan

    def build(self, plan: Plan) -> py_trees.behaviour.Behaviour:
        return build_tree(plan, backend=self.backend, clock=self.clock, config=self.config)

    def compile(self, text: str) -> Compiled:
        raw, plan = self.plan(text)
        return Compiled(text=text, parser=self.parser.name, raw=raw, plan=plan, root=self.build(plan))
