"""What the emulated Pupper v3 is: the stock robot's names, timings and controllers, as data.

The facts live in ``pupper_v3.json`` beside this module (each read from the robot's software;
the file names its sources). A ``commands_config.json`` whose ``robots`` section has a
``pupper-v3`` profile may rename the topics and services and choose the layout, so the emulator
and pupper_bt's backend agree on one file; everything else is the robot's, not pupper_bt's.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ..errors import ConfigError

__all__ = [
    "ControllerSpec",
    "EmulatorProfile",
    "LAYOUTS",
    "PROFILE_PATH",
    "ROBOT_PROFILE_NAME",
    "load_profile",
]

PROFILE_PATH = Path(__file__).with_name("pupper_v3.json")
ANIMATIONS_DIR = Path(__file__).with_name("animations")
ROBOT_PROFILE_NAME = "pupper-v3"
# "mux": the stock robot (cmd_vel_mux owns /cmd_vel, controllers start inactive); "no-mux": the
# course's lab layout (teleop publishes /cmd_vel itself, walking is active from the start).
LAYOUTS = ("mux", "no-mux")


@dataclass(frozen=True)
class ControllerSpec:
    """One controller as controller_manager loads it (config.yaml + the spawners in launch.py)."""

    name: str
    type: str
    claims: str  # "all" command interfaces, one interface name per joint, or "none"
    update_rate_hz: int
    active_at_start: bool = False
    init_duration_s: float | None = None  # walking controllers only: to the default pose
    fade_in_duration_s: float | None = None  # then the policy fades in

    @property
    def walks(self) -> bool:
        return self.init_duration_s is not None


@dataclass(frozen=True)
class EmulatorProfile:
    topics: dict[str, str]
    services: dict[str, str]
    mux_inputs: tuple[str, ...]
    joystick_inputs: tuple[str, ...]
    mux_timeout_s: float
    mux_deadband: float
    mux_period_s: float
    joints: tuple[str, ...]
    joint_command_interfaces: tuple[str, ...]
    joint_state_interfaces: tuple[str, ...]
    imu_sensor: str
    imu_state_interfaces: tuple[str, ...]
    default_joint_pos: tuple[float, ...]
    controllers: tuple[ControllerSpec, ...]
    default_strictness: str
    frame_rate_hz: float
    animation_init_s: float
    forward_controllers: tuple[str, ...]
    neural_controllers: tuple[str, ...]
    estop_button: int
    release_button: int
    switch_buttons: tuple[int, ...]
    joystick_controllers: tuple[str, ...]
    imu_hz: float
    joint_states_hz: float
    joint_states_throttled_hz: float
    control_hz: float
    state_hz: float
    imu_frame_id: str
    layout: str = "mux"
    animations_dir: Path = ANIMATIONS_DIR

    def controller(self, name: str) -> ControllerSpec | None:
        return next((c for c in self.controllers if c.name == name), None)

    def with_options(self, **changes: Any) -> "EmulatorProfile":
        """A copy with command-line choices (layout, rates, animation directory) applied."""
        return replace(self, **{k: v for k, v in changes.items() if v is not None})


def _controllers(data: list[dict], cm_rate_hz: int) -> tuple[ControllerSpec, ...]:
    out = []
    for item in data:
        walking = item.get("walking") or {}
        out.append(ControllerSpec(
            name=item["name"], type=item["type"], claims=item["claims"],
            update_rate_hz=int(item.get("update_rate_hz", cm_rate_hz)),
            active_at_start=bool(item.get("active_at_start", False)),
            init_duration_s=walking.get("init_duration_s"),
            fade_in_duration_s=walking.get("fade_in_duration_s")))
    return tuple(out)


def _robot_section(config_path: Path | None) -> dict:
    """The ``robots.pupper-v3`` section of a commands config, or {} (no file, no section)."""
    if config_path is None:
        return {}
    try:
        data = json.loads(Path(config_path).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ConfigError(f"cannot read {config_path} ({exc}): check the --config path") from exc
    robots = data.get("robots") if isinstance(data, dict) else None
    section = robots.get(ROBOT_PROFILE_NAME) if isinstance(robots, dict) else None
    return section if isinstance(section, dict) else {}


def load_profile(config_path: Path | None = None) -> EmulatorProfile:
    """The stock robot's profile, with the topic/service names and layout of ``config_path``'s
    ``robots.pupper-v3`` section when it has one. ConfigError names a bad value."""
    raw = json.loads(PROFILE_PATH.read_text(encoding="utf-8"))
    mux, anim, joy, rates = raw["mux"], raw["animation"], raw["estop_joystick"], raw["rates"]
    topics, services = dict(raw["topics"]), dict(raw["services"])
    mux_inputs = list(mux["inputs"])
    section = _robot_section(config_path)
    layout = section.get("layout", "mux")
    if layout not in LAYOUTS:
        raise ConfigError(f"robots.{ROBOT_PROFILE_NAME}.layout in {config_path} is {layout!r}: "
                          f"use one of {', '.join(LAYOUTS)}")
    for key, name in (section.get("topics") or {}).items():
        if key == "mux_input":  # pupper_bt's input must be one the mux listens to
            if name not in mux_inputs:
                raise ConfigError(f"robots.{ROBOT_PROFILE_NAME}.topics.mux_input {name!r} is not "
                                  f"a cmd_vel_mux input ({', '.join(mux_inputs)})")
        elif key in topics:
            topics[key] = name
    services.update({k: v for k, v in (section.get("services") or {}).items() if k in services})
    return EmulatorProfile(
        topics=topics, services=services, mux_inputs=tuple(mux_inputs),
        joystick_inputs=tuple(mux["joystick_inputs"]), mux_timeout_s=float(mux["timeout_s"]),
        mux_deadband=float(mux["deadband"]), mux_period_s=float(mux["period_s"]),
        joints=tuple(raw["joints"]),
        joint_command_interfaces=tuple(raw["joint_command_interfaces"]),
        joint_state_interfaces=tuple(raw["joint_state_interfaces"]),
        imu_sensor=raw["imu_sensor"], imu_state_interfaces=tuple(raw["imu_state_interfaces"]),
        default_joint_pos=tuple(float(v) for v in raw["default_joint_pos"]),
        controllers=_controllers(raw["controllers"], int(raw["controller_manager_update_rate_hz"])),
        default_strictness=raw["default_switch_strictness"],
        frame_rate_hz=float(anim["frame_rate_hz"]), animation_init_s=float(anim["init_duration_s"]),
        forward_controllers=tuple(anim["forward_controllers"]),
        neural_controllers=tuple(anim["neural_controllers"]),
        estop_button=int(joy["estop_button"]), release_button=int(joy["release_button"]),
        switch_buttons=tuple(int(b) for b in joy["switch_buttons"]),
        joystick_controllers=tuple(joy["controller_names"]),
        imu_hz=float(rates["imu_hz"]), joint_states_hz=float(rates["joint_states_hz"]),
        joint_states_throttled_hz=float(rates["joint_states_throttled_hz"]),
        control_hz=float(rates["control_hz"]), state_hz=float(rates["state_hz"]),
        imu_frame_id=raw["imu_frame_id"], layout=layout)
