"""The allowed commands and their parameters.

The command set is closed: :class:`Command` lists everything the robot may ever be asked to do, and
nothing a parser or language model says can add to it. The *parameters* of each command (speed,
how long it runs, how long it may take before it counts as failed) are data, loaded from
``commands_config.json`` so students can tune them without touching code.
"""

from __future__ import annotations

from enum import Enum
from importlib import resources
from pathlib import Path
from typing import Literal, Mapping

from pydantic import BaseModel, ConfigDict, Field, model_validator

from .errors import ConfigError
from .jsonfile import load_model

__all__ = ["Command", "CommandSpec", "CommandConfig", "load_config", "DEFAULT_CONFIG_PATH"]


class Command(str, Enum):
    """The eight commands the robot accepts. Order here is the order used in prompts and docs."""

    MOVE_FORWARD = "MOVE_FORWARD"
    MOVE_BACKWARD = "MOVE_BACKWARD"
    TURN_LEFT = "TURN_LEFT"
    TURN_RIGHT = "TURN_RIGHT"
    SIT = "SIT"
    STAND = "STAND"
    WAVE = "WAVE"
    STOP = "STOP"

    @property
    def spoken(self) -> str:
        """Human form used in printouts: ``MOVE_FORWARD`` -> ``move forward``."""
        return self.value.lower().replace("_", " ")

    def __str__(self) -> str:  # so f-strings show MOVE_FORWARD, not Command.MOVE_FORWARD
        return self.value


CommandKind = Literal["motion", "high_level", "stop"]


class CommandSpec(BaseModel):
    """How one command is carried out.

    ``motion`` commands drive ``/cmd_vel`` at (``linear_x_mps``, ``angular_z_radps``) for
    ``duration_s``; ``high_level`` commands send the ``high_level`` string and take ``duration_s`` to
    complete; ``stop`` zeroes the velocity and sends ``STOP``. ``timeout_s`` bounds how long the
    command may run before it fails and the robot is stopped.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    kind: CommandKind
    linear_x_mps: float = Field(0.0, ge=-1.0, le=1.0)
    angular_z_radps: float = Field(0.0, ge=-3.0, le=3.0)
    duration_s: float = Field(ge=0.0, le=30.0)
    timeout_s: float = Field(gt=0.0, le=60.0)
    high_level: str | None = None
    description: str = ""

    @model_validator(mode="after")
    def _consistent(self) -> "CommandSpec":
        if self.timeout_s < self.duration_s:
            raise ValueError(
                f"timeout_s ({self.timeout_s}) must be at least duration_s ({self.duration_s})"
            )
        if self.kind == "motion" and self.linear_x_mps == 0.0 and self.angular_z_radps == 0.0:
            raise ValueError("a motion command needs a non-zero linear_x_mps or angular_z_radps")
        if self.kind != "motion" and (self.linear_x_mps or self.angular_z_radps):
            raise ValueError(f"a {self.kind} command cannot set a velocity")
        if self.kind in ("high_level", "stop") and not self.high_level:
            raise ValueError(f"a {self.kind} command needs its high_level string (e.g. \"SIT\")")
        return self


class CommandConfig(BaseModel):
    """Every command's spec plus the plan-level limits. Immutable once loaded."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    max_commands: int = Field(8, ge=1, le=64)
    commands: Mapping[Command, CommandSpec]

    @model_validator(mode="after")
    def _complete(self) -> "CommandConfig":
        missing = [c.value for c in Command if c not in self.commands]
        if missing:
            raise ValueError(f"commands is missing {', '.join(missing)}")
        if self.commands[Command.STOP].kind != "stop":
            raise ValueError("STOP must have kind \"stop\"")
        return self

    def spec(self, command: Command | str) -> CommandSpec:
        return self.commands[Command(command)]

    @property
    def allowed(self) -> tuple[str, ...]:
        return tuple(c.value for c in Command)

    def json_schema(self) -> dict:
        """The JSON schema language models are asked to answer in: ``{"commands": [...]}``.

        Derived from the command enum so a server's structured-output mode can only produce
        allowed names. The answer is still sanitized: older servers ignore the schema.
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


def load_config(path: str | Path | None = None) -> CommandConfig:
    """Load and validate a commands config (the packaged default when ``path`` is None).

    Raises ConfigError with the offending field named, so a student who mistypes a key in
    ``commands_config.json`` sees which one.
    """
    source = Path(path) if path is not None else DEFAULT_CONFIG_PATH
    return load_model(source, CommandConfig, error=ConfigError, what="config file",
                      hint=f"check the --config path (the default is {DEFAULT_CONFIG_PATH})")
