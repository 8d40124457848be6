"""Robot profiles: how the allowed commands are carried out on one real robot (``robots`` in the config).

The packaged ``commands_config.json`` describes the simulator's commands (0.20 m/s, SIT/STAND/WAVE as
strings on ``/pupper/high_level_command``). A real Pupper v3 works differently (DESIGN 3.7): it does
not walk below 0.4 m/s, walking is a ros2_control controller that must be activated, postures and
tricks are recorded animations that last up to 14 s, and it has no wave. A profile says so, as data:

* ``layout``: ``mux`` (Twist on ``/llm_cmd_vel``, one input of ``cmd_vel_mux``, which zeroes the robot
  0.5 s after pupper_bt dies) or ``no-mux`` (Twist straight on ``/cmd_vel``; the controller holds the
  last Twist, so a killed pupper_bt leaves the robot walking: **not kill-safe**);
* ``topics``/``services``/controller names, as the robot's own software has them;
* ``speeds``: the band a motion's speed must be in, floor and ceiling (the robot's own tool refuses
  walking below 0.4 m/s and turning below 30 deg/s);
* ``commands``: per command, a speed or duration override (motions), an ``animation`` (a CSV stem
  the robot has) with its ``frames`` (the duration is frames / ``frame_rate_hz`` + ``blend_s``), or
  ``disabled`` with a one-line reason. STAND activates the walking controller; STOP is zero velocity.

:meth:`~pupper_bt.commands.CommandConfig.for_robot` makes the config a backend runs with: the
commands with the profile's overrides applied, every speed checked against the band (a speed
outside it is a ConfigError at load, like every other bound). This module knows nothing of
``commands.py`` (which imports it): it works on plain spec dicts and names.
"""

from __future__ import annotations

from typing import Any, Literal, Mapping

from pydantic import BaseModel, ConfigDict, Field, StrictFloat, StrictInt, StrictStr, model_validator

__all__ = [
    "RobotProfile", "ActiveRobot", "RobotCommand", "RobotTopics", "RobotServices", "SpeedBand", "Layout",
    "derive_commands", "check_motion", "MAX_ANIMATION_S", "MOTIONS", "PUPPER_V3",
]

#: The profile name the backend and ``KarelPupper(mode="real")`` use.
PUPPER_V3 = "pupper-v3"
#: The longest animation a command may play (the robot's longest is 13.7 s).
MAX_ANIMATION_S = 15.0
#: The built-in motions and the velocity field each one drives.
MOTIONS = {"MOVE_FORWARD": "linear_x_mps", "MOVE_BACKWARD": "linear_x_mps",
           "TURN_LEFT": "angular_z_radps", "TURN_RIGHT": "angular_z_radps"}

Layout = Literal["mux", "no-mux"]


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", defer_build=True)


class RobotTopics(_Frozen):
    """The robot's topics (absolute names, as its launch files have them)."""

    mux_input: StrictStr = "/llm_cmd_vel"
    cmd_vel: StrictStr = "/cmd_vel"
    active_source: StrictStr = "/cmd_vel_mux/active_source"
    animation_select: StrictStr = "/animation_controller_py/animation_select"
    emergency_stop: StrictStr = "/emergency_stop"
    imu: StrictStr = "/imu_sensor_broadcaster/imu"


class RobotServices(_Frozen):
    switch_controller: StrictStr = "/controller_manager/switch_controller"
    list_controllers: StrictStr = "/controller_manager/list_controllers"


class SpeedBand(_Frozen):
    """A motion's speed must be 0 or within [floor, ceiling] in magnitude, per axis."""

    min_linear_mps: StrictFloat = Field(0.4, ge=0.0)
    max_linear_mps: StrictFloat = Field(0.75, gt=0.0)
    min_angular_radps: StrictFloat = Field(0.52, ge=0.0)
    max_angular_radps: StrictFloat = Field(2.09, gt=0.0)

    @model_validator(mode="after")
    def _ordered(self) -> "SpeedBand":
        if self.min_linear_mps > self.max_linear_mps or self.min_angular_radps > self.max_angular_radps:
            raise ValueError("each floor (min_*) must be at most its ceiling (max_*)")
        return self


class RobotCommand(_Frozen):
    """How one command runs on this robot (every field optional; see the module doc)."""

    linear_x_mps: StrictFloat | None = None
    angular_z_radps: StrictFloat | None = None
    duration_s: StrictFloat | None = None
    timeout_s: StrictFloat | None = None
    animation: StrictStr | None = Field(None, pattern=r"^[A-Za-z0-9_.-]{1,120}$")
    frames: StrictInt | None = Field(None, gt=0, le=100_000)
    disabled: StrictStr | None = Field(None, min_length=3, max_length=200)

    @model_validator(mode="after")
    def _one_way(self) -> "RobotCommand":
        if self.disabled is not None and any(
                v is not None for v in (self.animation, self.linear_x_mps, self.angular_z_radps)):
            raise ValueError("a disabled command has no animation or speed: keep only \"disabled\"")
        if (self.animation is None) != (self.frames is None):
            raise ValueError("an animation needs both \"animation\" (the CSV stem) and \"frames\" "
                             "(its row count): the duration is frames / frame_rate_hz + blend_s")
        return self


class RobotProfile(_Frozen):
    """One robot's way of carrying out the commands (see the module doc)."""

    description: StrictStr = ""
    layout: Layout = "mux"
    topics: RobotTopics = Field(default_factory=RobotTopics)  # factories: no validation at import
    services: RobotServices = Field(default_factory=RobotServices)
    walking_controller: StrictStr = "neural_controller"
    #: Deactivated when walking is activated (strict switch): the other gait, the animation's.
    deactivate_on_stand: tuple[StrictStr, ...] = (
        "neural_controller_three_legged", "forward_position_controller", "forward_kp_controller",
        "forward_kd_controller")
    #: Active while an animation plays (the animation node switches to them itself).
    animation_controllers: tuple[StrictStr, ...] = (
        "forward_position_controller", "forward_kp_controller", "forward_kd_controller")
    #: After activation: 1.0 s to the default pose, then 1.0 s fade-in of the policy.
    stand_settle_s: StrictFloat = Field(2.0, ge=0.0, le=10.0)
    #: Twist re-publish rate; the mux drops an input silent for 0.5 s, so at least 20 Hz.
    publish_hz: StrictFloat = Field(20.0, ge=20.0, le=200.0)
    #: No IMU message for this long while a command runs: the robot is gone (FAILURE).
    feedback_stale_s: StrictFloat = Field(1.0, gt=0.0, le=10.0)
    #: How long a service call or the mux may take to answer before the command fails.
    answer_timeout_s: StrictFloat = Field(2.0, gt=0.0, le=10.0)
    frame_rate_hz: StrictFloat = Field(40.0, gt=0.0, le=1000.0)
    blend_s: StrictFloat = Field(1.0, ge=0.0, le=10.0)
    #: Added to an animation's duration for its timeout.
    animation_margin_s: StrictFloat = Field(3.0, ge=0.0, le=30.0)
    speeds: SpeedBand = Field(default_factory=SpeedBand)
    commands: Mapping[StrictStr, RobotCommand] = {}

    @property
    def motion_topic(self) -> str:
        return self.topics.mux_input if self.layout == "mux" else self.topics.cmd_vel

    @property
    def kill_safe(self) -> bool:
        """True in the mux layout: the mux zeroes the robot when pupper_bt stops publishing."""
        return self.layout == "mux"

    def animation_s(self, frames: int) -> float:
        return round(frames / self.frame_rate_hz + self.blend_s, 3)

    def animation(self, command: str) -> str | None:
        entry = self.commands.get(command)
        return entry.animation if entry is not None else None

    def disabled_reason(self, command: str) -> str | None:
        """Why ``command`` does not run on this robot, or None if it does."""
        entry = self.commands.get(command)
        if entry is not None and entry.disabled:
            return entry.disabled
        return None

    def layout_note(self) -> str:
        """One line for people: where motion goes and whether a killed pupper_bt stops the robot."""
        if self.kill_safe:
            return (f"layout mux: Twist on {self.topics.mux_input}; cmd_vel_mux zeroes the robot 0.5 s "
                    "after pupper_bt stops publishing (kill-safe)")
        return (f"layout no-mux: Twist straight on {self.topics.cmd_vel}: NOT kill-safe (the "
                "controller holds the last Twist; if pupper_bt is killed mid-walk the robot walks "
                "on until the joystick's e-stop)")


def derive_commands(profile: RobotProfile, name: str, commands: Mapping[str, dict]
                    ) -> tuple[dict[str, dict], dict[str, str]]:
    """The specs (plain dicts) a backend for ``profile`` runs, and the reason for each dropped one.

    Motions take the profile's speed and duration overrides; STAND waits ``stand_settle_s`` after
    the activation is confirmed; a posture or trick with an ``animation`` lasts its frames at the
    profile's frame rate plus the blend; a high-level command with neither is disabled here with
    a reason saying what to add (so a config that adds LIE_DOWN still loads)."""
    derived: dict[str, dict] = {}
    dropped: dict[str, str] = {}
    for command, spec in commands.items():
        entry = profile.commands.get(command, RobotCommand())
        spec = dict(spec)
        if entry.disabled:
            dropped[command] = f"{command} is disabled for the {name} robot: {entry.disabled}"
            continue
        kind = spec.get("kind")
        if kind == "motion":
            for field in ("linear_x_mps", "angular_z_radps", "duration_s"):
                if getattr(entry, field) is not None:
                    spec[field] = getattr(entry, field)
            # A motion after an animation stands the robot up first: its timeout has room for it.
            spec["timeout_s"] = entry.timeout_s or round(max(spec.get("timeout_s", 0.0), (
                spec.get("duration_s", 0.0) + profile.stand_settle_s + 2 * profile.answer_timeout_s)), 3)
        elif kind == "high_level" and command == "STAND":
            spec["duration_s"] = profile.stand_settle_s
            spec["timeout_s"] = entry.timeout_s or max(
                spec.get("timeout_s", 0.0), profile.stand_settle_s + 2 * profile.answer_timeout_s)
        elif kind == "high_level":
            if entry.animation is None:
                dropped[command] = (f"{command} has no animation on the {name} robot: add "
                                    f"robots.{name}.commands.{command}.animation and frames")
                continue
            spec["duration_s"] = profile.animation_s(entry.frames or 0)
            spec["timeout_s"] = entry.timeout_s or round(
                spec["duration_s"] + profile.animation_margin_s, 3)
        elif entry.timeout_s is not None:
            spec["timeout_s"] = entry.timeout_s
        derived[command] = spec
    return derived, dropped


def check_motion(profile: RobotProfile, name: str, command: str, spec: Any
                 ) -> tuple[str, float, str] | None:
    """``(field, value, message)`` if a motion's speed is outside the profile's band, else None."""
    band = profile.speeds
    for field, low, high, unit in (
            ("linear_x_mps", band.min_linear_mps, band.max_linear_mps, "m/s"),
            ("angular_z_radps", band.min_angular_radps, band.max_angular_radps, "rad/s")):
        value = getattr(spec, field)
        if value != 0.0 and not low <= abs(value) <= high:
            why = "too slow to move it" if abs(value) < low else "faster than it was trained for"
            return field, value, f"|{abs(value)}| {unit} is outside {name}'s band [{low}, {high}] ({why})"
    return None


class ActiveRobot(_Frozen):
    """The profile a config was derived for (``CommandConfig.robot``): its name, the profile, and
    why each command it leaves out does not run there."""

    name: StrictStr
    profile: RobotProfile
    dropped: Mapping[StrictStr, StrictStr] = {}
