"""The emulated Pupper v3 without ROS: the mux, controller_manager, the walking controllers, the
animation node and the joystick's e-stop node wired as on the robot, plus the body they move.

Every input method takes ``now_s`` and returns the log lines the robot's nodes would print
(prefixed with the node's name), so the ROS node (:mod:`.node`) only moves messages and a unit
test can drive it with a fake clock. Who moves the legs is whatever controller_manager has
active: a walking controller (its pose integrates the velocity it walks at), the forward command
controllers (the animation, or its last keyframe held), or nothing (damped).
"""

from __future__ import annotations

import math
from collections import deque

from .animation import Animation, AnimationPlayer
from .controllers import STRICTNESS_NAMES, BEST_EFFORT, ControllerManager, SwitchResult
from .mux import ZERO, CmdVelMux, Velocity
from .neural import NeuralController
from .profile import EmulatorProfile

__all__ = ["EmulatedRobot"]

_KEEP = 20  # recent animations / switch calls kept in the state


class EmulatedRobot:
    def __init__(self, *, profile: EmulatorProfile, animations: dict[str, Animation],
                 now_s: float) -> None:
        self.profile = profile
        self.layout = profile.layout
        self.start_s = now_s
        self.cm = ControllerManager(
            specs=profile.controllers, joints=profile.joints,
            joint_command_interfaces=profile.joint_command_interfaces,
            joint_state_interfaces=profile.joint_state_interfaces, imu_sensor=profile.imu_sensor,
            imu_state_interfaces=profile.imu_state_interfaces,
            default_strictness=profile.default_strictness)
        self.walkers = {spec.name: NeuralController(
            name=spec.name, init_duration_s=spec.init_duration_s,
            fade_in_duration_s=spec.fade_in_duration_s)
            for spec in profile.controllers if spec.walks}
        self.mux = (CmdVelMux(inputs=profile.mux_inputs, joystick_inputs=profile.joystick_inputs,
                              timeout_s=profile.mux_timeout_s, deadband=profile.mux_deadband,
                              now_s=now_s) if self.layout == "mux" else None)
        self.player = AnimationPlayer(animations=animations, frame_rate_hz=profile.frame_rate_hz,
                                      init_duration_s=profile.animation_init_s)
        self.x_m = self.y_m = self.theta_rad = 0.0
        self.velocity = ZERO
        self._last_step_s = now_s
        self._positions = tuple(0.0 for _ in profile.joints)  # homed, limp
        self._walk_from: tuple[float, ...] = self._positions
        self._phases: dict[str, str] = {}
        self._buttons: list[int] = []
        self._latest_walking = profile.joystick_controllers[0]
        self.last_cmd_vel: Velocity | None = None
        self.last_cmd_vel_s: float | None = None
        self.counts = {"cmd_vel_received": 0, "switch_calls": 0, "list_calls": 0,
                       "emergency_stops": 0, "animations_started": 0, "animations_completed": 0,
                       "animations_unknown": 0, "events": 0}
        self.animations: deque[dict] = deque(maxlen=_KEEP)
        self.unknown_animations: deque[str] = deque(maxlen=_KEEP)
        self.switches: deque[dict] = deque(maxlen=_KEEP)
        self.startup_events: list[str] = []
        if self.layout == "no-mux":  # the course's lab: walking is on when the robot is up
            self.startup_events = self.switch(activate=[profile.joystick_controllers[0]],
                                              deactivate=[], strictness=BEST_EFFORT, now_s=now_s,
                                              caller="startup")[1]

    # -- controller_manager -----------------------------------------------------------------
    def switch(self, *, activate: list[str], deactivate: list[str], strictness: int, now_s: float,
               caller: str = "service") -> tuple[SwitchResult, list[str]]:
        self.counts["switch_calls"] += 1
        before = self._positions_now(now_s)
        result = self.cm.switch(activate=list(activate), deactivate=list(deactivate),
                                strictness=strictness)
        for name in result.deactivated:
            if name in self.walkers:
                self.walkers[name].on_deactivate()
        for name in result.activated:
            if name in self.walkers:
                self.walkers[name].on_activate(now_s=now_s)
                self._walk_from = before
        if result.deactivated or result.activated:
            self._positions = before
            self.velocity = ZERO  # deactivated (damped) or re-activated (init): not walking
        self.switches.append({"t": now_s, "caller": caller, "activate": list(activate),
                              "deactivate": list(deactivate),
                              "strictness": STRICTNESS_NAMES.get(strictness, str(strictness)),
                              "ok": result.ok, "message": result.message})
        events = [f"[controller_manager] switch_controller from {caller}: "
                  f"activate={list(activate)} deactivate={list(deactivate)} "
                  f"strictness={STRICTNESS_NAMES.get(strictness, strictness)} -> ok={result.ok}"
                  + (f" message={result.message!r}" if result.message else "")]
        return result, events + self._phase_events(now_s)

    def list_controllers(self, *, now_s: float) -> tuple[list, list[str]]:
        self.counts["list_calls"] += 1
        infos = self.cm.list()
        summary = ", ".join(f"{i.name}={i.state}" for i in infos)
        return infos, [f"[controller_manager] list_controllers -> {summary}"]

    # -- topics -----------------------------------------------------------------------------
    def mux_input(self, *, topic: str, velocity: Velocity, now_s: float) -> list[str]:
        if self.mux is None:
            return []
        line = self.mux.on_input(topic=topic, velocity=velocity, now_s=now_s)
        return [f"[cmd_vel_mux] {line}"] if line else []

    def mux_tick(self, *, now_s: float) -> tuple[Velocity | None, list[str]]:
        if self.mux is None:
            return None, []
        tick = self.mux.tick(now_s=now_s)
        return tick.publish, [f"[cmd_vel_mux] {line}" for line in tick.events]

    def cmd_vel(self, *, velocity: Velocity, now_s: float) -> list[str]:
        self.counts["cmd_vel_received"] += 1
        self.last_cmd_vel = velocity
        self.last_cmd_vel_s = now_s
        for walker in self.walkers.values():
            walker.on_twist(velocity)
        return []

    def emergency_stop(self, *, now_s: float) -> list[str]:
        self.counts["emergency_stops"] += 1
        latched = [w.name for w in self.walkers.values() if w.on_emergency_stop()]
        if latched:
            self.velocity = ZERO
            return [f"[{name}] Emergency stop triggered" for name in latched]
        return ["[emulator] /emergency_stop received: no walking controller is active, so "
                "nothing changes (an animation keeps playing)"]

    def select_animation(self, *, name: str, now_s: float) -> list[str]:
        if name not in self.player.animations:
            self.counts["animations_unknown"] += 1
            self.unknown_animations.append(name)
            return [f"[animation_controller_py] Animation '{name[:80]}' not found"]
        # As animation_controller_py does, every time: forward controllers on, neural off.
        _, events = self.switch(activate=list(self.profile.forward_controllers),
                                deactivate=list(self.profile.neural_controllers),
                                strictness=BEST_EFFORT, now_s=now_s,
                                caller="animation_controller_py")
        self.player.select(name, now_s=now_s, positions=self._positions_now(now_s))
        self.counts["animations_started"] += 1
        duration = self.player.duration_s(name)
        self.animations.append({"name": name, "started_s": now_s, "ends_s": now_s + duration,
                                "frames": self.player.animations[name].frames})
        return [f"[animation_controller_py] Starting animation '{name}' "
                f"({self.player.animations[name].frames} frames at "
                f"{self.player.frame_rate_hz:g} fps after a {self.player.init_duration_s:g} s "
                f"blend: {duration:.2f} s)"] + events

    def joy(self, *, buttons: list[int], now_s: float) -> list[tuple]:
        """joy_util_node (estop_controller.cpp): rising edges -> ("estop",) / ("switch", a, d)."""
        def pressed(index: int, previous: list[int]) -> bool:
            now = len(buttons) > index and buttons[index] == 1
            was = len(previous) > index and previous[index] == 1
            return now and not was

        previous, self._buttons = self._buttons, list(buttons)
        names = list(self.profile.joystick_controllers)
        actions: list[tuple] = []
        if pressed(self.profile.estop_button, previous):
            actions.append(("estop",))
            actions.append(("switch", [], names))
        if pressed(self.profile.release_button, previous):
            actions.append(("switch", [self._latest_walking],
                            [n for n in names if n != self._latest_walking]))
        for index, button in enumerate(self.profile.switch_buttons):
            if pressed(button, previous):
                self._latest_walking = names[index]
                actions.append(("switch", [names[index]], [n for n in names if n != names[index]]))
        return actions

    # -- time -------------------------------------------------------------------------------
    def step(self, *, now_s: float) -> list[str]:
        """Advance the body to ``now_s``: pose, joint positions, animation and phase changes."""
        dt = max(0.0, now_s - self._last_step_s)
        self._last_step_s = now_s
        walker = self.walking_controller()
        velocity = walker.step(now_s) if walker is not None else ZERO
        # Integrate over the step at the mid-point heading.
        heading = self.theta_rad + 0.5 * velocity.angular_z_radps * dt
        self.x_m += (velocity.linear_x_mps * math.cos(heading)
                     - velocity.linear_y_mps * math.sin(heading)) * dt
        self.y_m += (velocity.linear_x_mps * math.sin(heading)
                     + velocity.linear_y_mps * math.cos(heading)) * dt
        self.theta_rad = math.remainder(self.theta_rad + velocity.angular_z_radps * dt, math.tau)
        self.velocity = velocity
        self._positions = self._positions_now(now_s)
        events = [f"[animation_controller_py] {line}" for line in self.player.tick(now_s)]
        self.counts["animations_completed"] += sum("completed" in line for line in events)
        return events + self._phase_events(now_s)

    def walking_controller(self) -> NeuralController | None:
        return next((w for w in self.walkers.values() if w.active), None)

    def legs(self, now_s: float) -> str:
        """inactive|init|fade_in|walking|estop (a walking controller), animation, hold, damped."""
        walker = self.walking_controller()
        if walker is not None:
            return walker.phase(now_s)
        if all(self.cm.is_active(n) for n in self.profile.forward_controllers):
            return "animation" if self.player.phase(now_s) is not None else "hold"
        return "damped"

    def _positions_now(self, now_s: float) -> tuple[float, ...]:
        walker = self.walking_controller()
        if walker is not None:
            phase = walker.phase(now_s)
            if phase == "init":
                alpha = (now_s - walker.activated_s) / walker.init_duration_s
                return tuple(a * (1 - alpha) + b * alpha
                             for a, b in zip(self._walk_from, self.profile.default_joint_pos))
            return self._positions if phase == "estop" else self.profile.default_joint_pos
        if all(self.cm.is_active(n) for n in self.profile.forward_controllers):
            positions = self.player.positions(now_s)
            return positions if positions is not None else self._positions
        return self._positions

    def joint_positions(self) -> tuple[float, ...]:
        return self._positions

    def _phase_events(self, now_s: float) -> list[str]:
        events = []
        for name, walker in self.walkers.items():
            phase = walker.phase(now_s)
            if self._phases.get(name, "inactive") != phase:
                self._phases[name] = phase
                events.append(f"[{name}] {_PHASE_LINES[phase].format(w=walker)}")
        return events

    # -- output -----------------------------------------------------------------------------
    def state(self, now_s: float) -> dict:
        walker = self.walking_controller()
        current = self.player.current
        return {
            "time_s": now_s, "layout": self.layout,
            "x_m": self.x_m, "y_m": self.y_m, "theta_rad": self.theta_rad,
            "linear_x_mps": self.velocity.linear_x_mps, "linear_y_mps": self.velocity.linear_y_mps,
            "angular_z_radps": self.velocity.angular_z_radps,
            "legs": self.legs(now_s),
            "walking_controller": walker.name if walker is not None else None,
            "held_command": walker.command.to_list() if walker is not None else None,
            "fade": walker.fade(now_s) if walker is not None else 0.0,
            "estop": walker.estop if walker is not None else False,
            "controllers": self.cm.states(),
            "active_source": self.mux.active_source if self.mux is not None else None,
            "mux_inputs": self.mux.inputs() if self.mux is not None else None,
            "last_cmd_vel": self.last_cmd_vel.to_list() if self.last_cmd_vel else None,
            "last_cmd_vel_s": self.last_cmd_vel_s,
            "animation": None if current is None else {
                "name": current.name, "phase": self.player.phase(now_s),
                "started_s": self.player.started_s,
                "ends_s": self.player.started_s + self.player.duration_s(current.name)},
            "recent_animations": list(self.animations),
            "unknown_animations": list(self.unknown_animations),
            "recent_switches": list(self.switches),
            **self.counts,
        }


_PHASE_LINES = {
    "inactive": "deactivated: commands zeroed, joints damped",
    "init": "activated: {w.init_duration_s:g} s to the default pose, then a "
            "{w.fade_in_duration_s:g} s fade-in (Twists before now are forgotten)",
    "fade_in": "policy fading in",
    "walking": "walking: follows the last /cmd_vel (held, no timeout)",
    "estop": "emergency stop: commands zeroed, joints damped until re-activated",
}
