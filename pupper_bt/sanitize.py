"""The one gate between anything a parser says and the robot.

``sanitize_commands()`` is deliberately small and fail-closed: it tolerates the formatting language
models wrap their answers in (case, bullets, numbering, commas, code fences, JSON), but every item
that remains must *be* an allowed command. One unknown item and the whole plan becomes ``[STOP]``:
a plan that is partly misunderstood is not executed in part.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from typing import Iterable

from .commands import Command

__all__ = ["Plan", "sanitize_commands", "DEFAULT_MAX_COMMANDS"]

DEFAULT_MAX_COMMANDS = 8
# Longer than any honest answer for <= 64 commands; bounds the work done on hostile input.
_MAX_RAW_CHARS = 20_000
_MAX_REJECTED_SHOWN = 10
_MAX_ITEM_SHOWN = 60

_ALLOWED = {c.value: c for c in Command}
_FENCE = re.compile(r"^\s*```[\w-]*\s*$")
# "- ", "* ", "• ", "1. ", "2) ", "(3) ", "#4 " in front of an item.
_BULLET = re.compile(r"^(?:[-*+•·]+|\(?\d{1,3}[.):]|#\d{1,3})\s*")
_SEPARATORS = re.compile(r"[\n\r,;]+")


@dataclass(frozen=True)
class Plan:
    """The validated result: the commands to run, and why anything was thrown out.

    ``reason`` is None when the parser's answer was accepted as it stood; otherwise it says why the
    plan was replaced by ``[STOP]`` and ``rejected`` lists the offending items.
    """

    commands: tuple[Command, ...]
    rejected: tuple[str, ...] = ()
    reason: str | None = None

    def __iter__(self):
        # So lab code can write `for command in sanitize_commands(raw): ...` as with a list.
        return iter(self.commands)

    def __len__(self) -> int:
        return len(self.commands)

    @property
    def refused(self) -> bool:
        return self.reason is not None

    @property
    def names(self) -> list[str]:
        return [c.value for c in self.commands]

    @classmethod
    def stop(cls, reason: str | None, rejected: Iterable[str] = ()) -> "Plan":
        return cls((Command.STOP,), tuple(rejected), reason)

    @classmethod
    def of(cls, commands: Iterable[Command | str]) -> "Plan":
        """A plan from trusted command names (tree files, tests); unknown names raise ValueError."""
        return cls(tuple(Command(str(c).upper()) for c in commands))


def _shorten(item: str) -> str:
    item = item.encode("unicode_escape", "backslashreplace").decode("ascii")
    return item if len(item) <= _MAX_ITEM_SHOWN else item[: _MAX_ITEM_SHOWN - 3] + "..."


def _json_items(text: str) -> list[str] | None:
    """Items of a JSON list, or of a {"commands": [...]} object; None if ``text`` is not JSON."""
    if not text or text[0] not in "[{":
        return None
    try:
        data = json.loads(text)
    except (ValueError, RecursionError):
        return None
    if isinstance(data, dict):
        data = data.get("commands")
    if not isinstance(data, list):
        return ["<JSON without a commands list>"]
    return [item if isinstance(item, str) else json.dumps(item) for item in data]


def _normalise(item: str) -> str:
    item = _BULLET.sub("", item.strip()).strip()
    item = item.strip("`'\"").strip()
    if item.endswith("."):
        item = item[:-1].rstrip()
    return re.sub(r"\s+", "_", item).upper()


def sanitize_commands(
    raw: str | Iterable[str] | None, *, max_commands: int = DEFAULT_MAX_COMMANDS
) -> Plan:
    """Validate a parser's raw answer into a :class:`Plan`. Never raises; fail-closed.

    ``raw`` is a string or a list of lines (the lab calls ``sanitize_commands(raw.splitlines())``).
    The result contains only allowed commands: the parser's commands in order, or ``[STOP]`` with
    the reason when anything in the answer is not an allowed command, the answer is empty, or it
    has more than ``max_commands`` commands.
    """
    try:
        if raw is None:
            return Plan.stop("empty answer")
        if isinstance(raw, (bytes, bytearray)):
            raw = raw.decode("utf-8", errors="replace")
        if not isinstance(raw, str):
            raw = "\n".join(str(line) for line in raw)
    except Exception as exc:  # a hostile iterable: refuse rather than propagate
        return Plan.stop(f"unreadable answer ({type(exc).__name__})")
    if len(raw) > _MAX_RAW_CHARS:
        return Plan.stop(f"answer too long ({len(raw)} characters)", [_shorten(raw)])

    lines = [line for line in raw.splitlines() if not _FENCE.match(line)]
    text = "\n".join(lines).strip()
    items = _json_items(text)
    if items is None:
        items = _SEPARATORS.split(text)
    items = [i for i in (item.strip() for item in items) if i]
    if not items:
        return Plan.stop("empty answer")

    commands: list[Command] = []
    rejected: list[str] = []
    for item in items:
        command = _ALLOWED.get(_normalise(item))
        if command is None:
            rejected.append(item)
        else:
            commands.append(command)
    if rejected:
        shown = [_shorten(r) for r in rejected[:_MAX_REJECTED_SHOWN]]
        more = f" (+{len(rejected) - len(shown)} more)" if len(rejected) > len(shown) else ""
        return Plan.stop(
            f"not an allowed command: {', '.join(repr(s) for s in shown)}{more}", shown
        )
    if len(commands) > max_commands:
        return Plan.stop(
            f"plan of {len(commands)} commands is longer than max_commands={max_commands}",
        )
    return Plan(tuple(commands))
