"""One command: its name, its kind, its spec and the physical bounds every spec must keep.

The eight built-in commands are :class:`Command` members so code can name them (``Command.STOP``);
a config may add *high-level* commands of its own (a ``LIE_DOWN`` posture, say): their names are
validated (:data:`COMMAND_NAME_PATTERN`) and they become ``Command`` values too, so no code
changes for them. A high-level command's spec says what the robot *is* while it runs (see
:class:`CommandSpec`: ``posture``, ``blocks_motion``, ``state_word``), which is all the simulators
need to model it, and ``colour`` is how the marker and the console draw it.

The config that holds the specs (the allow-list, :func:`load_config`) is :mod:`pupper_bt.commands`;
``from pupper_bt.commands import Command, CommandSpec`` keeps working.
"""

from __future__ import annotations

import re
from enum import Enum
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, StrictBool, StrictFloat, StrictStr, field_validator
from pydantic_core import InitErrorDetails, PydanticCustomError

from .robot_profile import MAX_ANIMATION_S

__all__ = [
    "Command", "CommandSpec", "CommandKind", "Limits", "COMMAND_NAME_PATTERN", "CEILING_LINEAR_MPS",
    "CEILING_ANGULAR_RADPS", "MAX_DURATION_S", "DEFAULT_MAX_LINEAR_MPS", "DEFAULT_MAX_ANGULAR_RADPS",
    "MAX_DURATION_BY_KIND", "MAX_TIMEOUT_S", "DEFAULT_MAX_TRAVEL_M", "DEFAULT_MAX_ROTATION_RAD",
    "CEILING_TRAVEL_M", "CEILING_ROTATION_RAD", "check_spec", "bound_error",
]

#: What a command name looks like (built-in or defined by a config).
COMMAND_NAME_PATTERN = r"[A-Z][A-Z_]{1,31}"
_NAME = re.compile(COMMAND_NAME_PATTERN)

#: Pupper v3's own velocity caps: a config's ``limits`` may raise the defaults up to these, no further.
CEILING_LINEAR_MPS = 0.75
CEILING_ANGULAR_RADPS = 2.1
#: The speeds allowed when a config has no ``limits`` block (a small robot on a lab table).
DEFAULT_MAX_LINEAR_MPS = 0.3
DEFAULT_MAX_ANGULAR_RADPS = 1.2
#: The longest one motion may run: a plan is re-checked by a person between utterances.
MAX_DURATION_S = 3.0
#: Per kind: a motion keeps the 3 s cap; a posture or trick may be a recorded animation (the real
#: Pupper's last up to 13.7 s) and moves the robot on the spot.
MAX_DURATION_BY_KIND = {"motion": MAX_DURATION_S, "high_level": MAX_ANIMATION_S, "stop": MAX_DURATION_S}
#: The longest a command may take before it counts as failed and the robot is stopped.
MAX_TIMEOUT_S = 60.0
#: The motion budget of one request: the distance walked and the angle turned, summed over the
#: plan (|speed| x duration of each motion). The defaults fit every plan the default config can
#: make (8 x 0.2 m = 1.6 m; 8 x 0.8 rad = 6.4 rad) with room to spare: 2 m, about two full turns.
DEFAULT_MAX_TRAVEL_M = 2.0
DEFAULT_MAX_ROTATION_RAD = 12.6
#: How far a config may raise the budget: a room's length, about eight turns.
CEILING_TRAVEL_M = 10.0
CEILING_ROTATION_RAD = 50.0


class Command(str, Enum):
    """A command name. The eight built-ins are members; order here is the order used in prompts.

    ``Command("LIE_DOWN")`` gives a config-defined command (any name matching
    :data:`COMMAND_NAME_PATTERN`); it is *not* an allowed command by itself: only a config that
    defines it makes it one (``config.is_enabled``), and ``sanitize_commands`` checks exactly that.
    ``list(Command)`` is the built-ins only.
    """

    MOVE_FORWARD = "MOVE_FORWARD"
    MOVE_BACKWARD = "MOVE_BACKWARD"
    TURN_LEFT = "TURN_LEFT"
    TURN_RIGHT = "TURN_RIGHT"
    SIT = "SIT"
    STAND = "STAND"
    WAVE = "WAVE"
    STOP = "STOP"

    @classmethod
    def _missing_(cls, value: object) -> "Command | None":
        # A pseudo-member, as enum.Flag makes them: cached so Command("X") is Command("X").
        if not isinstance(value, str) or not _NAME.fullmatch(value):
            return None
        member = cls._value2member_map_.get(value)
        if member is None:
            member = str.__new__(cls, value)
            member._name_ = value
            member._value_ = value
            cls._value2member_map_[value] = member
        return member

    @property
    def builtin(self) -> bool:
        """True for the eight commands the lab defines, False for a config-defined one."""
        return self._name_ in type(self).__members__

    @property
    def spoken(self) -> str:
        """Human form used in printouts: ``MOVE_FORWARD`` -> ``move forward``."""
        return self.value.lower().replace("_", " ")

    def __str__(self) -> str:  # so f-strings show MOVE_FORWARD, not Command.MOVE_FORWARD
        return self.value


CommandKind = Literal["motion", "high_level", "stop"]

# The direction each built-in motion must have: (sign of linear_x_mps, sign of angular_z_radps).
_MOTION_SIGNS: dict[Command, tuple[int, int]] = {
    Command.MOVE_FORWARD: (1, 0),
    Command.MOVE_BACKWARD: (-1, 0),
    Command.TURN_LEFT: (0, 1),
    Command.TURN_RIGHT: (0, -1),
}
_SIGN_WORDS = {1: "positive", -1: "negative", 0: "0"}


class CommandSpec(BaseModel):
    """How one command is carried out.

    ``motion`` commands drive ``/cmd_vel`` at (``linear_x_mps``, ``angular_z_radps``) for
    ``duration_s``; ``high_level`` commands send the ``high_level`` string (the command's own name)
    and take ``duration_s`` to complete; ``stop`` zeroes the velocity and sends ``STOP``.
    ``timeout_s`` bounds how long the command may run before it fails and the robot is stopped.
    ``phrases`` are what people say for it ("lie down"), used by the prompt and the mock parser.
    ``posture``, ``blocks_motion`` and ``state_word`` tell the simulators what a high-level
    command does to the robot, so a config-added one is modelled, not ignored.
    """

    model_config = ConfigDict(frozen=True, extra="forbid", defer_build=True)

    kind: CommandKind
    linear_x_mps: StrictFloat = 0.0
    angular_z_radps: StrictFloat = 0.0
    duration_s: StrictFloat = Field(ge=0.0)
    timeout_s: StrictFloat = Field(gt=0.0)
    high_level: StrictStr | None = None
    description: StrictStr = ""
    phrases: tuple[StrictStr, ...] = Field(default=(), max_length=32)
    #: high_level only. "held": the robot stays in it until the next posture (SIT, STAND);
    #: "gesture": it lasts ``duration_s``, then the robot stands again (WAVE).
    posture: Literal["held", "gesture"] = "held"
    #: high_level only: while the robot is in this posture it ignores velocity and says so
    #: (SIT: the robot has to stand up before it can walk).
    blocks_motion: StrictBool = False
    #: high_level only: how reports name the robot in this posture ("ignored: sitting ..."); the
    #: command's spoken name ("lie down") when left out.
    state_word: StrictStr | None = Field(None, min_length=1, max_length=30)
    #: How the RViz marker and the console draw the robot in this state, ``#rrggbb``; left out, a
    #: colour derived from the name (the same on every run, see ``CommandConfig.colour``).
    colour: StrictStr | None = Field(None, pattern=r"^#[0-9a-fA-F]{6}$")

    @field_validator("phrases")
    @classmethod
    def _phrases(cls, phrases: tuple[str, ...]) -> tuple[str, ...]:
        cleaned = tuple(" ".join(p.split()) for p in phrases)
        for phrase in cleaned:
            if not phrase or len(phrase) > 60:
                raise ValueError("each phrase must be 1 to 60 characters of what people say")
        return cleaned


class Limits(BaseModel):
    """The config's own speed caps; each may be raised only up to Pupper v3's ceiling."""

    model_config = ConfigDict(frozen=True, extra="forbid", defer_build=True)

    max_linear_mps: StrictFloat = DEFAULT_MAX_LINEAR_MPS
    max_angular_radps: StrictFloat = DEFAULT_MAX_ANGULAR_RADPS

    @field_validator("max_linear_mps")
    @classmethod
    def _linear(cls, value: float) -> float:
        if not 0.0 < value <= CEILING_LINEAR_MPS:
            raise PydanticCustomError(
                "limit_ceiling", "{value} m/s is outside (0, {ceiling}]: Pupper v3's cap is {ceiling} m/s",
                {"value": value, "ceiling": CEILING_LINEAR_MPS})
        return value

    @field_validator("max_angular_radps")
    @classmethod
    def _angular(cls, value: float) -> float:
        if not 0.0 < value <= CEILING_ANGULAR_RADPS:
            raise PydanticCustomError(
                "limit_ceiling",
                "{value} rad/s is outside (0, {ceiling}]: Pupper v3's cap is about {ceiling} rad/s",
                {"value": value, "ceiling": CEILING_ANGULAR_RADPS})
        return value


def bound_error(loc: tuple[str, ...], value: Any, message: str) -> InitErrorDetails:
    return InitErrorDetails(type=PydanticCustomError("physical_bound", message), loc=loc, input=value)


def check_spec(name: Command, spec: CommandSpec, limits: Limits) -> InitErrorDetails | None:
    """The first physical bound ``spec`` breaks, located at its field; None when it keeps them all."""
    loc = ("commands", name.value)
    if name in _MOTION_SIGNS:
        if spec.kind != "motion":
            return bound_error(loc + ("kind",), spec.kind, f"{name} is a motion: its kind must be \"motion\"")
        for field, sign in zip(("linear_x_mps", "angular_z_radps"), _MOTION_SIGNS[name]):
            value = getattr(spec, field)
            if (value > 0) - (value < 0) != sign:
                return bound_error(loc + (field,), value,
                              f"{name} needs {field} {_SIGN_WORDS[sign]}, not {value} "
                              "(the command's name fixes its direction)")
    elif name is Command.STOP:
        if spec.kind != "stop":
            return bound_error(loc + ("kind",), spec.kind, "STOP must have kind \"stop\"")
    elif spec.kind != "high_level":
        what = "SIT, STAND and WAVE are" if name.builtin else "a command the config adds is"
        return bound_error(loc + ("kind",), spec.kind,
                      f"{what} high-level: kind must be \"high_level\" (only the four built-in "
                      "motions may move the robot)")
    if spec.kind != "high_level":
        for field, default in (("posture", "held"), ("blocks_motion", False), ("state_word", None)):
            if getattr(spec, field) != default:
                return bound_error(loc + (field,), getattr(spec, field),
                                   f"only a high-level command has a posture: remove {field}")
    if spec.kind == "motion" and spec.high_level is not None:
        return bound_error(loc + ("high_level",), spec.high_level,
                      "a motion command sends no high-level string: remove high_level")
    if spec.kind != "motion":
        for field in ("linear_x_mps", "angular_z_radps"):
            if getattr(spec, field) != 0.0:
                return bound_error(loc + (field,), getattr(spec, field),
                              f"a {spec.kind} command carries no velocity: set {field} to 0 or remove it")
        if spec.high_level not in (None, name.value):
            return bound_error(loc + ("high_level",), spec.high_level,
                          f"the high-level string of {name} must be its own name {name.value!r}")
    if abs(spec.linear_x_mps) > limits.max_linear_mps:
        return bound_error(loc + ("linear_x_mps",), spec.linear_x_mps,
                      f"|{spec.linear_x_mps}| m/s is above the limit {limits.max_linear_mps} m/s "
                      f"(limits.max_linear_mps may be raised up to {CEILING_LINEAR_MPS})")
    if abs(spec.angular_z_radps) > limits.max_angular_radps:
        return bound_error(loc + ("angular_z_radps",), spec.angular_z_radps,
                      f"|{spec.angular_z_radps}| rad/s is above the limit {limits.max_angular_radps} "
                      f"rad/s (limits.max_angular_radps may be raised up to {CEILING_ANGULAR_RADPS})")
    if spec.duration_s > MAX_DURATION_BY_KIND[spec.kind]:
        return bound_error(loc + ("duration_s",), spec.duration_s,
                      f"{spec.duration_s} s is above the limit {MAX_DURATION_BY_KIND[spec.kind]} s "
                      f"per {spec.kind} command" + (" (repeat the command for longer)"
                                                    if spec.kind == "motion" else ""))
    if spec.timeout_s < spec.duration_s:
        return bound_error(loc + ("timeout_s",), spec.timeout_s,
                      f"timeout_s ({spec.timeout_s}) must be at least duration_s ({spec.duration_s})")
    if spec.timeout_s > MAX_TIMEOUT_S:
        return bound_error(loc + ("timeout_s",), spec.timeout_s, f"timeout_s must be at most {MAX_TIMEOUT_S} s")
    return None
