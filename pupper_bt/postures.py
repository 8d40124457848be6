"""The postures the kinematic model knows, built from the commands config (no fixed set in code).

Every high-level command in the config is a posture, described by its spec (see
:class:`~pupper_bt.command_spec.CommandSpec`): ``posture`` ("held" until the next one, or a timed
"gesture" after which the robot stands again), ``blocks_motion`` (velocity is ignored while in
it) and ``state_word`` (how the reports name it). A config that adds ``LIE_DOWN`` therefore gets
it modelled by both simulators with no code change; STOP is not a posture (it latches zero
velocity, see :mod:`pupper_bt.kinematics`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .command_spec import Command

__all__ = ["Posture", "PostureSpec", "postures", "packaged_postures", "START_POSTURE", "IGNORED_MESSAGE"]

#: A posture is named by the high-level command that sets it: ``Posture.SIT is Command.SIT``, and
#: ``Posture("LIE_DOWN")`` for one a config adds.
Posture = Command
#: Where the robot starts, and where a gesture returns to: the real Pupper stands up when powered.
START_POSTURE = Command.STAND
# What both simulators print once per ignored motion; ``reason`` is the posture's state_word.
IGNORED_MESSAGE = "ignored: {reason} ({label}); the robot moves only after " + START_POSTURE.value


@dataclass(frozen=True)
class PostureSpec:
    """What one high-level command does to the modelled robot (from its config spec).

    ``gesture_s`` is None for a held posture, else how long the gesture lasts before the robot
    stands again; ``blocks_motion``: velocity is ignored while in it, for ``state_word``."""

    name: str
    gesture_s: float | None = None
    blocks_motion: bool = False
    state_word: str = ""


def postures(config: Any = None) -> dict[str, PostureSpec]:
    """{high-level string: PostureSpec} for a CommandConfig's high-level commands (the packaged
    config when None). STAND is always there: the robot starts in it."""
    if config is None:
        from .commands import load_config  # the packaged file, read once

        config = load_config()
    table = {START_POSTURE.value: PostureSpec(name=START_POSTURE.value, state_word="standing")}
    for name, spec in config.commands.items():
        if spec.kind != "high_level":
            continue
        key = (spec.high_level or name.value).upper()
        table[key] = PostureSpec(
            name=key, gesture_s=spec.duration_s if spec.posture == "gesture" else None,
            blocks_motion=spec.blocks_motion, state_word=spec.state_word or Command(key).spoken)
    return table


_PACKAGED: dict[str, PostureSpec] | None = None


def packaged_postures() -> dict[str, PostureSpec]:
    """The packaged config's postures (read once; a fresh dict each call)."""
    global _PACKAGED
    if _PACKAGED is None:
        _PACKAGED = postures()
    return dict(_PACKAGED)
