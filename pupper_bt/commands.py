"""The allowed commands, their parameters and the physical limits they must stay within.

``commands_config.json`` is the allow-list: a command the file does not list is disabled
everywhere (the sanitizer refuses it, the prompt and the language models' JSON schema leave it
out), and STOP can never be removed. The eight built-in commands are :class:`Command` members so
code can name them (``Command.STOP``); a config may add *high-level* commands of its own (a
``LIE_DOWN`` posture, say): their names are validated (``[A-Z][A-Z_]{1,31}``) and they become
``Command`` values too, so no code changes for them.

Every number is checked against physical bounds before anything runs, whichever parser is used:
the direction of each built-in motion is fixed by its name (MOVE_FORWARD cannot drive backward),
speeds stay within ``limits`` (0.3 m/s and 1.2 rad/s unless the config raises them, never past
Pupper v3's own caps :data:`CEILING_LINEAR_MPS` and :data:`CEILING_ANGULAR_RADPS`), a command
lasts at most :data:`MAX_DURATION_S`, and booleans are not numbers.
"""

from __future__ import annotations

import re
from enum import Enum
from importlib import resources
from pathlib import Path
from typing import Any, Literal, Mapping

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    StrictFloat,
    StrictInt,
    StrictStr,
    ValidationError,
    field_validator,
    model_validator,
)
from pydantic_core import InitErrorDetails, PydanticCustomError

from .errors import ConfigError
from .hints import flag_hint
from . import robot_profile
from .jsonfile import load_checked
from .robot_profile import MAX_ANIMATION_S, ActiveRobot, RobotProfile, check_motion, derive_commands

__all__ = [
    "Command", "CommandSpec", "CommandConfig", "Limits", "load_config", "DEFAULT_CONFIG_PATH",
    "COMMAND_NAME_PATTERN", "CEILING_LINEAR_MPS", "CEILING_ANGULAR_RADPS", "MAX_DURATION_S",
    "DEFAULT_MAX_LINEAR_MPS", "DEFAULT_MAX_ANGULAR_RADPS", "MAX_DURATION_BY_KIND",
    "DEFAULT_MAX_TRAVEL_M", "DEFAULT_MAX_ROTATION_RAD", "CEILING_TRAVEL_M", "CEILING_ROTATION_RAD",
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


def _bound(loc: tuple[str, ...], value: Any, message: str) -> InitErrorDetails:
    return InitErrorDetails(type=PydanticCustomError("physical_bound", message), loc=loc, input=value)


def _check_spec(name: Command, spec: CommandSpec, limits: Limits) -> InitErrorDetails | None:
    """The first physical bound ``spec`` breaks, located at its field; None when it keeps them all."""
    loc = ("commands", name.value)
    if name in _MOTION_SIGNS:
        if spec.kind != "motion":
            return _bound(loc + ("kind",), spec.kind, f"{name} is a motion: its kind must be \"motion\"")
        for field, sign in zip(("linear_x_mps", "angular_z_radps"), _MOTION_SIGNS[name]):
            value = getattr(spec, field)
            if (value > 0) - (value < 0) != sign:
                return _bound(loc + (field,), value,
                              f"{name} needs {field} {_SIGN_WORDS[sign]}, not {value} "
                              "(the command's name fixes its direction)")
    elif name is Command.STOP:
        if spec.kind != "stop":
            return _bound(loc + ("kind",), spec.kind, "STOP must have kind \"stop\"")
    elif spec.kind != "high_level":
        what = "SIT, STAND and WAVE are" if name.builtin else "a command the config adds is"
        return _bound(loc + ("kind",), spec.kind,
                      f"{what} high-level: kind must be \"high_level\" (only the four built-in "
                      "motions may move the robot)")
    if spec.kind == "motion" and spec.high_level is not None:
        return _bound(loc + ("high_level",), spec.high_level,
                      "a motion command sends no high-level string: remove high_level")
    if spec.kind != "motion":
        for field in ("linear_x_mps", "angular_z_radps"):
            if getattr(spec, field) != 0.0:
                return _bound(loc + (field,), getattr(spec, field),
                              f"a {spec.kind} command carries no velocity: set {field} to 0 or remove it")
        if spec.high_level not in (None, name.value):
            return _bound(loc + ("high_level",), spec.high_level,
                          f"the high-level string of {name} must be its own name {name.value!r}")
    if abs(spec.linear_x_mps) > limits.max_linear_mps:
        return _bound(loc + ("linear_x_mps",), spec.linear_x_mps,
                      f"|{spec.linear_x_mps}| m/s is above the limit {limits.max_linear_mps} m/s "
                      f"(limits.max_linear_mps may be raised up to {CEILING_LINEAR_MPS})")
    if abs(spec.angular_z_radps) > limits.max_angular_radps:
        return _bound(loc + ("angular_z_radps",), spec.angular_z_radps,
                      f"|{spec.angular_z_radps}| rad/s is above the limit {limits.max_angular_radps} "
                      f"rad/s (limits.max_angular_radps may be raised up to {CEILING_ANGULAR_RADPS})")
    if spec.duration_s > MAX_DURATION_BY_KIND[spec.kind]:
        return _bound(loc + ("duration_s",), spec.duration_s,
                      f"{spec.duration_s} s is above the limit {MAX_DURATION_BY_KIND[spec.kind]} s "
                      f"per {spec.kind} command" + (" (repeat the command for longer)"
                                                    if spec.kind == "motion" else ""))
    if spec.timeout_s < spec.duration_s:
        return _bound(loc + ("timeout_s",), spec.timeout_s,
                      f"timeout_s ({spec.timeout_s}) must be at least duration_s ({spec.duration_s})")
    if spec.timeout_s > MAX_TIMEOUT_S:
        return _bound(loc + ("timeout_s",), spec.timeout_s, f"timeout_s must be at most {MAX_TIMEOUT_S} s")
    return None


class CommandConfig(BaseModel):
    """The allow-list: every enabled command's spec, the plan-level limits. Immutable once loaded."""

    model_config = ConfigDict(frozen=True, extra="forbid", defer_build=True)

    max_commands: StrictInt = Field(8, ge=1, le=64)
    max_travel_m: StrictFloat = DEFAULT_MAX_TRAVEL_M
    max_rotation_rad: StrictFloat = DEFAULT_MAX_ROTATION_RAD
    limits: Limits = Field(default_factory=Limits)  # a factory: no validation at import
    commands: Mapping[Command, CommandSpec]
    #: Real robots' profiles by name (see robot_profile.py); each is checked at load.
    robots: Mapping[StrictStr, RobotProfile] = {}
    #: Set on a config made by for_robot(): the robot it runs on.
    robot: ActiveRobot | None = None

    @field_validator("max_travel_m", "max_rotation_rad")
    @classmethod
    def _budget(cls, value: float, info: Any) -> float:
        ceiling, unit = ((CEILING_TRAVEL_M, "m") if info.field_name == "max_travel_m"
                         else (CEILING_ROTATION_RAD, "rad"))
        if not 0.0 < value <= ceiling:
            raise PydanticCustomError(
                "budget_ceiling", "{value} {unit} is outside (0, {ceiling}]: the ceiling of one "
                "request's budget is {ceiling} {unit}", {"value": value, "unit": unit, "ceiling": ceiling})
        return value

    @field_validator("commands", mode="before")
    @classmethod
    def _names(cls, commands: Any) -> Any:
        if isinstance(commands, Mapping):
            for name in commands:
                if not isinstance(name, str) or not _NAME.fullmatch(name):
                    raise PydanticCustomError(
                        "command_name",
                        "{name} is not a command name: use capitals and underscores "
                        "(like LIE_DOWN), 2 to 32 characters",
                        {"name": repr(name)[:40]})
        return commands

    @model_validator(mode="after")
    def _within_bounds(self) -> "CommandConfig":
        if Command.STOP not in self.commands:
            raise ValidationError.from_exception_data(type(self).__name__, [_bound(
                ("commands",), None, "STOP cannot be removed: it is how the robot is always stopped")])
        # Fill in the high-level string from the name (frozen: rebuild the mapping once).
        filled: dict[Command, CommandSpec] = {}
        said_for: dict[str, Command] = {}
        for name, spec in self.commands.items():
            problem = _check_spec(name, spec, self.limits)
            if self.robot is not None and spec.kind == "motion":  # the robot's band says more
                bad = check_motion(self.robot.profile, self.robot.name, name.value, spec)
                if bad is not None:
                    problem = _bound(("commands", name.value, bad[0]), bad[1], bad[2])
            for phrase in spec.phrases:
                other = said_for.setdefault(phrase.lower(), name)
                if other is not name and problem is None:
                    problem = _bound(("commands", name.value, "phrases"), phrase,
                                     f"{phrase!r} is already a phrase of {other}: a phrase names one command")
            if problem is None and spec.kind == "motion":
                alone = self._over_budget(((name, spec),))
                if alone:
                    problem = _bound(("commands", name.value, "duration_s"), spec.duration_s,
                                     f"{name} alone {alone}")
            if problem is not None:
                raise ValidationError.from_exception_data(type(self).__name__, [problem])
            if spec.kind != "motion" and spec.high_level is None:
                spec = spec.model_copy(update={"high_level": name.value})
            filled[name] = spec
        object.__setattr__(self, "commands", filled)
        for robot in self.robots:  # a profile that cannot run is an error now, not on the robot
            self._derive(robot)
        return self

    def _derive(self, robot: str) -> "CommandConfig":
        specs = {name.value: spec.model_dump() for name, spec in self.commands.items()}
        profile = self.robots[robot]
        derived, dropped = derive_commands(profile, robot, specs)
        band = profile.speeds
        kept = {k: getattr(self, k) for k in type(self).model_fields
                if k not in ("commands", "limits", "robots", "robot")}
        data = {**kept, "commands": derived,
                "limits": {"max_linear_mps": min(band.max_linear_mps, CEILING_LINEAR_MPS),
                           "max_angular_radps": min(band.max_angular_radps, CEILING_ANGULAR_RADPS)},
                "robot": ActiveRobot(name=robot, profile=profile, dropped=dropped)}
        try:
            return type(self).model_validate(data)
        except ValidationError as exc:  # located in the profile, where the fix goes
            first = exc.errors()[0]
            loc = tuple(first["loc"])
            where = ("robots", robot) + (loc if loc[:1] != ("limits",) else ("speeds",) + loc[1:])
            raise ValidationError.from_exception_data(type(self).__name__, [
                _bound(where, first.get("input"), first["msg"])]) from exc

    def for_robot(self, robot: str) -> "CommandConfig":
        """The config a backend for ``robot`` (a ``robots`` entry, e.g. "pupper-v3") runs with: the
        profile's speeds, animations and disabled commands applied, checked against its band.
        ConfigError (one line) if the config has no such profile."""
        if self.robot is not None and self.robot.name == robot:
            return self
        if robot not in self.robots:
            have = ", ".join(self.robots) or "none"
            raise ConfigError(f"the commands config has no robots.{robot} section (it has: {have}): "
                              "copy it from the packaged commands_config.json")
        return self._derive(robot)

    def _over_budget(self, steps: Any) -> str | None:
        travel_m = sum(abs(spec.linear_x_mps) * spec.duration_s for _, spec in steps)
        rotation_rad = sum(abs(spec.angular_z_radps) * spec.duration_s for _, spec in steps)
        if travel_m > self.max_travel_m + 1e-9:
            return (f"travels {travel_m:.2f} m, more than max_travel_m={self.max_travel_m:g} m "
                    "allowed per request")
        if rotation_rad > self.max_rotation_rad + 1e-9:
            return (f"turns {rotation_rad:.2f} rad, more than max_rotation_rad="
                    f"{self.max_rotation_rad:g} rad allowed per request")
        return None

    def plan_problem(self, commands: Any) -> str | None:
        """Why a plan of ``commands`` must not run with this config, or None: a disabled command,
        more than ``max_commands``, or a total travel or rotation over the motion budget
        (``max_travel_m``, ``max_rotation_rad``), computed from each motion's speed and duration.
        The one check every plan passes before anything runs (see :func:`pupper_bt.guard.admit`)."""
        commands = list(commands)
        for command in commands:
            if not self.is_enabled(command):
                return self.refusal(str(command))
        if len(commands) > self.max_commands:
            return f"plan of {len(commands)} commands is longer than max_commands={self.max_commands}"
        over = self._over_budget([(c, self.commands[Command(c)]) for c in commands])
        return f"the plan {over}" if over else None

    def spec(self, command: Command | str) -> CommandSpec:
        """The spec of an enabled command; ConfigError (one line) for a disabled or unknown one."""
        try:
            return self.commands[Command(command)]
        except (KeyError, ValueError) as exc:
            raise ConfigError(self.refusal(str(command))) from exc

    def is_enabled(self, command: Command | str) -> bool:
        try:
            return Command(command) in self.commands
        except ValueError:
            return False

    def refusal(self, name: str) -> str:
        """Why ``name`` is not allowed, in the words the sanitizer and the CLI print."""
        try:
            command = Command(name)
        except ValueError:
            return f"{name!r} is not an allowed command"
        if self.robot is not None and command.value in self.robot.dropped:
            return self.robot.dropped[command.value]
        if command.builtin:
            return f"{command} is disabled in commands_config.json"
        return f"{command} is not a command in commands_config.json"

    @property
    def enabled(self) -> tuple[Command, ...]:
        """The enabled commands: built-ins in the lab's order, then the config's own, in file order."""
        builtins = [c for c in Command if c in self.commands]
        extras = [c for c in self.commands if not c.builtin]
        return tuple(builtins + extras)

    @property
    def allowed(self) -> tuple[str, ...]:
        return tuple(c.value for c in self.enabled)

    @property
    def disabled(self) -> tuple[Command, ...]:
        """Built-in commands this config leaves out."""
        return tuple(c for c in Command if c not in self.commands)

    def json_schema(self) -> dict:
        """The JSON schema language models are asked to answer in: ``{"commands": [...]}``.

        Derived from this config's allow-list so a server's structured-output mode can only produce
        enabled names. The answer is still sanitized: older servers ignore the schema.
        """
        return {
            "type": "object",
            "properties": {
                "commands": {
                    "type": "array",
                    "items": {"type": "string", "enum": list(self.allowed)},
                    "maxItems": self.max_commands,
                }
            },
            "required": ["commands"],
            "additionalProperties": False,
        }


DEFAULT_CONFIG_PATH = Path(str(resources.files("pupper_bt") / "commands_config.json"))
_DEFAULT: CommandConfig | None = None


def load_config(path: str | Path | None = None) -> CommandConfig:
    """Load and validate a commands config (the packaged default when ``path`` is None).

    Raises ConfigError with the offending field and the bound named, so a student who mistypes a
    key or a speed in ``commands_config.json`` sees which one; nothing runs with a bad config.
    """
    global _DEFAULT
    if path is None and _DEFAULT is not None:
        return _DEFAULT  # immutable, and the sanitizer's default: read the packaged file once
    source = Path(path) if path is not None else DEFAULT_CONFIG_PATH
    # Through the user's cache (pupper_bt.cache): the same bytes checked by the same code before.
    config = load_checked(source, CommandConfig, error=ConfigError, what="config file",
                          hint=f"check the {flag_hint('--config', '--config ')}path (the default "
                          f"is {DEFAULT_CONFIG_PATH})", code=(__file__, robot_profile.__file__))
    if path is None:
        _DEFAULT = config
    return config

