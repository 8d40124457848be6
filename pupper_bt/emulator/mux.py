"""cmd_vel_mux as the robot runs it (ros2_ws/src/cmd_vel_mux/src/cmd_vel_mux_node.cpp).

Inputs in priority order (first wins). A joystick input counts as active only when a component
exceeds the deadband; any other input is active on any message, zeros included. An input is
dropped ``timeout_s`` after its last activity. Every ``period_s`` the highest-priority active
input's last Twist goes to /cmd_vel; with no active input one zero Twist is published when the
winner changes to "none" and then nothing (so the controller, which holds its last command, holds
zero). The winner's name (or "none") is published when it changes.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["CmdVelMux", "MuxTick", "Velocity", "ZERO"]


@dataclass(frozen=True)
class Velocity:
    """The three Twist components the walking policy reads."""

    linear_x_mps: float = 0.0
    linear_y_mps: float = 0.0
    angular_z_radps: float = 0.0

    def scaled(self, factor: float) -> "Velocity":
        return Velocity(self.linear_x_mps * factor, self.linear_y_mps * factor,
                        self.angular_z_radps * factor)

    @property
    def is_zero(self) -> bool:
        return self.linear_x_mps == 0.0 and self.linear_y_mps == 0.0 and self.angular_z_radps == 0.0

    def to_list(self) -> list[float]:
        return [self.linear_x_mps, self.linear_y_mps, self.angular_z_radps]


ZERO = Velocity()


@dataclass(frozen=True)
class MuxTick:
    """What one timer period produced: a Twist to publish (or None) and the winner."""

    publish: Velocity | None
    active_source: str
    source_changed: bool
    events: tuple[str, ...]


class _Input:
    def __init__(self, topic: str, priority: int, now_s: float) -> None:
        self.topic = topic
        self.priority = priority
        self.active = False
        self.received = False
        self.last_activity_s = now_s
        self.velocity = ZERO


class CmdVelMux:
    """The mux's state machine; the node feeds it messages and calls :meth:`tick` every period."""

    def __init__(self, *, inputs: tuple[str, ...], joystick_inputs: tuple[str, ...],
                 timeout_s: float, deadband: float, now_s: float) -> None:
        self._inputs = {topic: _Input(topic, i, now_s) for i, topic in enumerate(inputs)}
        self._joystick = frozenset(joystick_inputs)
        self.timeout_s = timeout_s
        self.deadband = deadband
        self.active_source = "none"

    @property
    def topics(self) -> tuple[str, ...]:
        return tuple(self._inputs)

    def inputs(self) -> dict[str, dict]:
        """Each input's activity, for the emulator's state."""
        return {t: {"active": s.active, "received": s.received,
                    "last_activity_s": s.last_activity_s if s.received else None}
                for t, s in self._inputs.items()}

    def on_input(self, *, topic: str, velocity: Velocity, now_s: float) -> str | None:
        """A Twist arrived on ``topic``; returns the robot's log line if the input became active."""
        source = self._inputs[topic]
        source.velocity = velocity
        source.received = True
        if topic in self._joystick:
            moved = max(abs(velocity.linear_x_mps), abs(velocity.linear_y_mps),
                        abs(velocity.angular_z_radps)) > self.deadband
            if not moved:
                return None
            source.last_activity_s = now_s
            if not source.active:
                source.active = True
                return f"Input {topic} activated (deadband exceeded)"
            return None
        source.last_activity_s = now_s
        if not source.active:
            source.active = True
            return f"Input {topic} activated"
        return None

    def tick(self, *, now_s: float) -> MuxTick:
        events = []
        for source in self._inputs.values():
            if source.active and now_s - source.last_activity_s > self.timeout_s:
                source.active = False
                events.append(f"Input {source.topic} timed out")
        best = min((s for s in self._inputs.values() if s.active and s.received),
                   key=lambda s: s.priority, default=None)
        velocity, active = (best.velocity, best.topic) if best is not None else (ZERO, "none")
        changed = active != self.active_source
        publish = velocity if (active != "none" or changed) else None
        if changed:
            self.active_source = active
            events.append(f"Active source: {active}")
        return MuxTick(publish=publish, active_source=active, source_changed=changed,
                       events=tuple(events))
