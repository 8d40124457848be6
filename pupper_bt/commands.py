"""The allowed commands, their parameters and the physical limits they must stay within.

``commands_config.json`` is the allow-list: a command the file does not list is disabled
everywhere (the sanitizer refuses it, the prompt and the language models' JSON schema leave it
out), and STOP can never be removed. A config may add *high-level* commands of its own (a
``LIE_DOWN`` posture, say): they run on every backend and in both simulators with no code change
(the simulators model them from the spec's ``posture``/``blocks_motion``, see
:mod:`pupper_bt.command_spec`, where :class:`Command` and :class:`CommandSpec` live).

Every number is checked against physical bounds before anything runs, whichever parser is used:
the direction of each built-in motion is fixed by its name (MOVE_FORWARD cannot drive backward),
speeds stay within ``limits`` (0.3 m/s and 1.2 rad/s unless the config raises them, never past
Pupper v3's own caps :data:`CEILING_LINEAR_MPS` and :data:`CEILING_ANGULAR_RADPS`), a command
lasts at most :data:`MAX_DURATION_S`, and booleans are not numbers.
"""

from __future__ import annotations

import colorsys
import zlib
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

from pydantic import BaseModel, ConfigDict, Field, StrictFloat, StrictInt, StrictStr, ValidationError
from pydantic import field_validator, model_validator
from pydantic_core import PydanticCustomError

from .command_spec import (
    _NAME, CEILING_ANGULAR_RADPS, CEILING_LINEAR_MPS, CEILING_ROTATION_RAD, CEILING_TRAVEL_M,
    COMMAND_NAME_PATTERN, DEFAULT_MAX_ANGULAR_RADPS, DEFAULT_MAX_LINEAR_MPS, DEFAULT_MAX_ROTATION_RAD,
    DEFAULT_MAX_TRAVEL_M, MAX_DURATION_BY_KIND, MAX_DURATION_S, Command, CommandSpec, Limits,
)
from .command_spec import bound_error as _bound
from .command_spec import check_spec as _check_spec
from .errors import ConfigError
from .hints import flag_hint
from . import command_spec, robot_profile
from .jsonfile import load_checked
from .robot_profile import ActiveRobot, RobotProfile, check_motion, derive_commands

__all__ = [
    "Command", "CommandSpec", "CommandConfig", "Limits", "load_config", "DEFAULT_CONFIG_PATH",
    "COMMAND_NAME_PATTERN", "CEILING_LINEAR_MPS", "CEILING_ANGULAR_RADPS", "MAX_DURATION_S",
    "DEFAULT_MAX_LINEAR_MPS", "DEFAULT_MAX_ANGULAR_RADPS", "MAX_DURATION_BY_KIND",
    "DEFAULT_MAX_TRAVEL_M", "DEFAULT_MAX_ROTATION_RAD", "CEILING_TRAVEL_M", "CEILING_ROTATION_RAD",
]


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

    def colour(self, state: str) -> str:
        """``#rrggbb`` to draw the robot in ``state`` (a posture, or STOP) with: the command's
        ``colour`` in this config, else one derived from the name alone (a hue from its CRC-32),
        so a config-added LIE_DOWN has the same colour on the marker and the console, every run."""
        try:
            spec = self.commands.get(Command(state))
        except ValueError:
            spec = None
        if spec is not None and spec.colour is not None:
            return spec.colour.lower()
        hue = (zlib.crc32(str(state).encode("utf-8")) % 360) / 360.0
        red, green, blue = colorsys.hsv_to_rgb(hue, 0.65, 0.85)
        return "#" + "".join(f"{round(c * 255):02x}" for c in (red, green, blue))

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
                          f"is {DEFAULT_CONFIG_PATH})",
                          code=(__file__, command_spec.__file__, robot_profile.__file__))
    if path is None:
        _DEFAULT = config
    return config
