"""controller_manager's switch and list semantics (ros2_control jazzy, controller_manager.cpp).

``switch`` follows ``ControllerManager::switch_controller_cb`` step by step for the cases a
Pupper can meet: unknown names, activating an active controller, deactivating an inactive one
(STRICT aborts the whole request, BEST_EFFORT drops the offending name), an empty result ("no
controllers need to be activated or deactivated", ok), and command interfaces still claimed by a
controller that is not being deactivated (an error whatever the strictness). A switch that passes
happens at once (the robot's real-time loop does it within one 2 ms cycle). Chained controllers,
fallback controllers and hardware components do not exist on a Pupper and are not modelled.
"""

from __future__ import annotations

from dataclasses import dataclass

from .profile import ControllerSpec

__all__ = ["BEST_EFFORT", "STRICT", "AUTO", "FORCE_AUTO", "STRICTNESS_NAMES", "ControllerInfo",
           "ControllerManager", "SwitchResult"]

# SwitchController.srv's constants.
BEST_EFFORT, STRICT, AUTO, FORCE_AUTO = 1, 2, 3, 4
STRICTNESS_NAMES = {0: "DEFAULT", BEST_EFFORT: "BEST_EFFORT", STRICT: "STRICT", AUTO: "AUTO",
                    FORCE_AUTO: "FORCE_AUTO"}


@dataclass(frozen=True)
class SwitchResult:
    ok: bool
    message: str
    activated: tuple[str, ...] = ()
    deactivated: tuple[str, ...] = ()


@dataclass(frozen=True)
class ControllerInfo:
    """One ListControllers entry (controller_manager_msgs/ControllerState)."""

    name: str
    state: str
    type: str
    update_rate_hz: int
    claimed_interfaces: tuple[str, ...]
    required_command_interfaces: tuple[str, ...]
    required_state_interfaces: tuple[str, ...]


class ControllerManager:
    """The controllers' states and the interfaces they claim; time-free (the caller stamps)."""

    def __init__(self, *, specs: tuple[ControllerSpec, ...], joints: tuple[str, ...],
                 joint_command_interfaces: tuple[str, ...],
                 joint_state_interfaces: tuple[str, ...], imu_sensor: str,
                 imu_state_interfaces: tuple[str, ...], default_strictness: str) -> None:
        self._specs = {spec.name: spec for spec in specs}
        self._order = [spec.name for spec in specs]
        self._all_commands = tuple(f"{j}/{i}" for j in joints for i in joint_command_interfaces)
        self._all_states = (tuple(f"{j}/{i}" for j in joints for i in joint_state_interfaces)
                            + tuple(f"{imu_sensor}/{i}" for i in imu_state_interfaces))
        self._joints = joints
        self._active = {spec.name for spec in specs if spec.active_at_start}
        self._default = STRICT if default_strictness == "strict" else BEST_EFFORT

    # -- queries ----------------------------------------------------------------------------
    def is_active(self, name: str) -> bool:
        return name in self._active

    def states(self) -> dict[str, str]:
        return {name: self.state(name) for name in self._order}

    def state(self, name: str) -> str:
        return "active" if name in self._active else "inactive"

    def command_interfaces(self, name: str) -> tuple[str, ...]:
        claims = self._specs[name].claims
        if claims == "all":
            return self._all_commands
        if claims == "none":
            return ()
        return tuple(f"{j}/{claims}" for j in self._joints)

    def state_interfaces(self, name: str) -> tuple[str, ...]:
        spec = self._specs[name]
        if spec.claims == "all":
            return self._all_states
        if spec.claims == "none":  # the broadcasters read every state interface
            return self._all_states
        return ()

    def list(self) -> list[ControllerInfo]:
        out = []
        for name in self._order:
            spec = self._specs[name]
            commands = self.command_interfaces(name)
            out.append(ControllerInfo(
                name=name, state=self.state(name), type=spec.type,
                update_rate_hz=spec.update_rate_hz,
                claimed_interfaces=commands if name in self._active else (),
                required_command_interfaces=commands,
                required_state_interfaces=self.state_interfaces(name)))
        return out

    # -- the service ------------------------------------------------------------------------
    def switch(self, *, activate: list[str], deactivate: list[str],
               strictness: int) -> SwitchResult:
        """SwitchController; on success the states have changed when this returns."""
        if strictness == 0:
            strictness = self._default
        elif strictness in (AUTO, FORCE_AUTO):
            strictness = BEST_EFFORT  # "not currently implemented. Defaulting to BEST_EFFORT"
        strict = strictness == STRICT

        deact_req: list[str] = []
        act_req: list[str] = []
        for names, request, action in ((deactivate, deact_req, "deactivate"),
                                       (activate, act_req, "activate")):
            ok = True
            for name in names:
                if name not in self._specs:
                    message = (f"Could not {action} controller with name '{name}' because no "
                               f"controller with this name exists")
                    if strict:
                        return SwitchResult(False, message)
                    ok = bool(request)  # BEST_EFFORT: an error only if nothing was found yet
                else:
                    ok = True
                    request.append(name)
            if not ok:
                return SwitchResult(False, message)

        for name in list(act_req):
            if name in self._active and name not in deact_req:
                if strict:
                    return SwitchResult(False, f"Controller with name '{name}' is already active.")
                act_req.remove(name)
        for name in list(deact_req):
            if name not in self._active:
                if strict:
                    return SwitchResult(False, f"Controller with name '{name}' can not be "
                                               f"deactivated since it is not active.")
                deact_req.remove(name)
        if not act_req and not deact_req:
            return SwitchResult(True, "After checking the controllers, no controllers need to be "
                                      "activated or deactivated.")

        problem = self._interfaces_problem(act_req, deact_req)
        if problem:
            return SwitchResult(False, problem)
        self._active.difference_update(deact_req)
        self._active.update(act_req)
        return SwitchResult(True, "", activated=tuple(act_req), deactivated=tuple(deact_req))

    def _interfaces_problem(self, act_req: list[str], deact_req: list[str]) -> str:
        """check_for_interfaces_availability_to_activate: '' if every activation can claim."""
        freed = {i for name in deact_req for i in self.command_interfaces(name)}
        claimed = {i for name in self._active for i in self.command_interfaces(name)}
        future: set[str] = set()
        for name in act_req:
            if name in deact_req:
                continue  # restarted in the same request
            for interface in self.command_interfaces(name):
                if interface in claimed and interface not in freed:
                    return (f"Unable to activate controller '{name}' since the command interface "
                            f"'{interface}' is currently claimed by another controller.")
                if interface in future:
                    return (f"Unable to activate controller '{name}' since the command interface "
                            f"'{interface}' will be used by another controller that is being "
                            f"activated.")
                future.add(interface)
        return ""
