"""The one gate between anything a parser says and the robot.

``sanitize_commands()`` is deliberately small and fail-closed: it tolerates the formatting language
models wrap their answers in (case, bullets, numbering, commas, code fences, JSON), but every item
that remains must *be* an allowed command. One unknown item and the whole plan becomes ``[STOP]``:
a plan that is partly misunderstood is not executed in part.

"Allowed" means enabled in the commands config (``config=``, the packaged one by default): a
command removed from ``commands_config.json`` is refused with "WAVE is disabled in
commands_config.json", and one the config adds (``LIE_DOWN``) is accepted.
"""

from __future__ import annotations

import json
import logging
import re
from dataclasses import dataclass
from typing import Iterable

from .commands import Command, CommandConfig, load_config

__all__ = ["Plan", "sanitize_commands", "answer_items", "DEFAULT_MAX_COMMANDS"]

log = logging.getLogger("pupper_bt")

DEFAULT_MAX_COMMANDS = 8
# Longer than any honest answer for <= 64 commands; bounds the work done on hostile input.
_MAX_RAW_CHARS = 20_000
_MAX_REJECTED_SHOWN = 10
_MAX_ITEM_SHOWN = 60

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
    def of(cls, commands: Iterable[Command | str], *, config: CommandConfig | None = None) -> "Plan":
        """A plan from trusted command names (tree files, tests).

        A name that is not a command name raises ValueError; with ``config``, so does a command the
        config does not enable (without it, the config that runs the plan checks that).
        """
        plan = cls(tuple(Command(str(c).upper()) for c in commands))
        if config is not None:
            for command in plan.commands:
                if not config.is_enabled(command):
                    raise ValueError(config.refusal(command.value))
        return plan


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


def _items(raw: str) -> list[str]:
    lines = [line for line in raw.splitlines() if not _FENCE.match(line)]
    text = "\n".join(lines).strip()
    items = _json_items(text)
    if items is None:
        items = _SEPARATORS.split(text)
    return [i for i in (item.strip() for item in items) if i]


def answer_items(raw: str | None) -> list[str]:
    """The items of a parser's answer as the sanitizer reads them, *not* validated.

    A JSON answer (``{"commands": ["TURN_LEFT", "SIT"]}``) gives its list; text gives its lines
    (code fences dropped, commas and semicolons split). ``"\n".join(answer_items(raw))`` is the
    lab's "commands, one per line" form of a model's JSON answer; it still must be sanitized.
    """
    if not raw or len(raw) > _MAX_RAW_CHARS:
        return [raw] if raw else []
    return _items(raw)


def sanitize_commands(
    raw: str | Iterable[str] | None,
    *,
    max_commands: int | None = None,
    config: CommandConfig | None = None,
) -> Plan:
    """Validate a parser's raw answer into a :class:`Plan`. Never raises; fail-closed.

    ``raw`` is a string or a list of lines (the lab calls ``sanitize_commands(raw.splitlines())``).
    The result contains only commands ``config`` enables (the packaged config when None): the
    parser's commands in order, or ``[STOP]`` with the reason when anything in the answer is not
    an enabled command, the answer is empty, or it has more than ``max_commands`` commands (the
    config's ``max_commands`` when not given).
    """
    try:
        config = config if config is not None else load_config()
    except Exception as exc:  # fail-closed even if the packaged config is broken
        log.error("sanitize_commands: no valid commands config, refusing every plan: %s", exc)
        return Plan.stop(f"no valid commands config ({exc})")
    if max_commands is None:
        max_commands = config.max_commands
    try:
        if raw is None:
            return Plan.stop("empty answer")
        if isinstance(raw, (bytes, bytearray)):
            raw = raw.decode("utf-8", errors="replace")
        if not isinstance(raw, str):
            raw = "\n".join(str(line) for line in raw)
    except Exception as exc:  # a hostile iterable: refuse rather than propagate
        log.warning("sanitize_commands: unreadable answer, refused: %r", exc)
        return Plan.stop(f"unreadable answer ({type(exc).__name__})")
    if len(raw) > _MAX_RAW_CHARS:
        return Plan.stop(f"answer too long ({len(raw)} characters)", [_shorten(raw)])

    items = _items(raw)
    if not items:
        return Plan.stop("empty answer")

    allowed = {c.value: c for c in config.enabled}
    commands: list[Command] = []
    rejected: list[str] = []
    disabled: list[str] = []
    for item in items:
        name = _normalise(item)
        command = allowed.get(name)
        if command is not None:
            commands.append(command)
        elif name in Command.__members__:
            disabled.append(name)  # a built-in the config leaves out: say so, not "unknown"
        else:
            rejected.append(item)
    if rejected or disabled:
        reasons = []
        for name in dict.fromkeys(disabled):
            reasons.append(config.refusal(name))
        shown = [_shorten(r) for r in rejected[:_MAX_REJECTED_SHOWN]]
        if shown:
            more = f" (+{len(rejected) - len(shown)} more)" if len(rejected) > len(shown) else ""
            reasons.append(f"not an allowed command: {', '.join(repr(s) for s in shown)}{more}")
        return Plan.stop("; ".join(reasons), [*dict.fromkeys(disabled), *shown])
    if len(commands) > max_commands:
        return Plan.stop(
            f"plan of {len(commands)} commands is longer than max_commands={max_commands}",
        )
    return Plan(tuple(commands))
