"""The one kinematic model of Pupper, shared by both simulators so they cannot disagree.

The in-process :class:`~pupper_bt.backends.sim.SimBackend` and the ROS 2 simulator node
(``python -m pupper_bt.sim``) both feed velocity and high-level commands into a
:class:`KinematicModel` and read :class:`Pose` back. No ROS here: plain Python on timestamps the
caller supplies (read from an injected clock), so it is unit-tested on a fake clock.

Model, in order of precedence:

* **STOP latches** zero velocity until the next *motion* (a non-zero velocity command). Zero
  velocity commands and posture commands do not release it.
* **Staleness**: a velocity command is good for ``stale_after_s`` (0.5 s) after it arrives; after
  that the robot stands still. A publisher that dies must not leave the robot walking, so a live
  publisher re-sends its command (the ROS bridge does, at 20 Hz).
* **Unicycle**: x, y, theta integrate ``linear_x`` along the heading and ``angular_z`` about z,
  exactly (arc integration, not Euler), so the result does not depend on how often anyone looks.
  Integration is event-exact: a new command first integrates the old one up to its arrival time,
  and a stale command integrates only up to the moment it went stale.
* **Posture**: STAND (the start), SIT, WAVE are states set by high-level commands; they do not
  move the robot. A velocity command while sitting is integrated like any other (the model is a
  checker of command streams, not a gait simulator).
"""

from __future__ import annotations

import logging
import math
from dataclasses import asdict, dataclass
from enum import Enum

__all__ = ["Posture", "HIGH_LEVEL_COMMANDS", "Pose", "KinematicModel", "STALE_AFTER_S"]

log = logging.getLogger("pupper_bt")

STALE_AFTER_S = 0.5


class Posture(str, Enum):
    STAND = "STAND"
    SIT = "SIT"
    WAVE = "WAVE"

    def __str__(self) -> str:
        return self.value


# What /pupper/high_level_command accepts; anything else is ignored (and logged).
HIGH_LEVEL_COMMANDS = ("SIT", "STAND", "WAVE", "STOP")


def _wrap(theta_rad: float) -> float:
    """Heading in [-pi, pi)."""
    return (theta_rad + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class Pose:
    """The robot at one instant.

    ``state`` is what the lab's simulator prints: the posture, or ``STOP`` while a STOP sent after
    the last posture command is latched. ``linear_x_mps``/``angular_z_radps`` are the *effective*
    velocity (zero when stale or stopped), not the last one commanded.
    """

    x_m: float
    y_m: float
    theta_rad: float
    state: str
    posture: Posture
    stopped: bool
    linear_x_mps: float
    angular_z_radps: float
    time_s: float

    @property
    def moving(self) -> bool:
        return self.linear_x_mps != 0.0 or self.angular_z_radps != 0.0

    @property
    def line(self) -> str:
        """``pose x=0.00, y=0.00, theta=0.00, state=STAND``, the lab simulator's printout."""
        return (
            f"pose x={self.x_m:.2f}, y={self.y_m:.2f}, theta={self.theta_rad:.2f}, "
            f"state={self.state}"
        )

    def to_dict(self) -> dict:
        data = asdict(self)
        data["posture"] = self.posture.value
        return data


class KinematicModel:
    """Integrates commands into a :class:`Pose`. Timestamps are seconds on the caller's clock.

    Not thread-safe: the ROS node calls it from its single executor thread, the SimBackend from
    the tick loop. Timestamps earlier than the last one seen are treated as "now" (no going back).
    """

    def __init__(self, *, start_s: float = 0.0, stale_after_s: float = STALE_AFTER_S) -> None:
        if stale_after_s <= 0:
            raise ValueError("stale_after_s must be positive")
        self.stale_after_s = stale_after_s
        self._t = float(start_s)
        self._x = 0.0
        self._y = 0.0
        self._theta = 0.0
        self._v = 0.0
        self._w = 0.0
        self._cmd_t = float(start_s)
        self._posture = Posture.STAND
        self._stop_latched = False
        self._stop_shown = False  # STOP came after the last posture command: show state=STOP

    # -- inputs -----------------------------------------------------------------------------
    def command_velocity(self, *, linear_x_mps: float, angular_z_radps: float, now_s: float) -> None:
        """A velocity command (a Twist) arriving at ``now_s``. Non-finite values count as zero."""
        self._advance(now_s)
        v, w = float(linear_x_mps), float(angular_z_radps)
        if not (math.isfinite(v) and math.isfinite(w)):
            log.warning("kinematics: non-finite velocity (%r, %r) treated as zero", v, w)
            v, w = 0.0, 0.0
        if (v != 0.0 or w != 0.0) and self._stop_latched:
            log.info("kinematics: motion command releases the STOP latch")
            self._stop_latched = False
            self._stop_shown = False
        self._v, self._w = v, w
        self._cmd_t = self._t

    def high_level(self, command: str, *, now_s: float) -> bool:
        """A high-level command (SIT, STAND, WAVE, STOP) at ``now_s``; False if not one of those."""
        self._advance(now_s)
        name = str(command).strip().upper()
        if name not in HIGH_LEVEL_COMMANDS:
            log.warning("kinematics: ignoring unknown high-level command %r", command)
            return False
        if name == "STOP":
            self._stop_latched = True
            self._stop_shown = True
            self._v = self._w = 0.0
        else:
            self._posture = Posture(name)
            self._stop_shown = False
        return True

    # -- output -----------------------------------------------------------------------------
    def pose(self, now_s: float) -> Pose:
        """The pose at ``now_s`` (integrating up to it)."""
        self._advance(now_s)
        v, w = self._effective(self._t)
        return Pose(
            x_m=self._x,
            y_m=self._y,
            theta_rad=self._theta,
            state="STOP" if self._stop_shown else self._posture.value,
            posture=self._posture,
            stopped=self._stop_latched,
            linear_x_mps=v,
            angular_z_radps=w,
            time_s=self._t,
        )

    # -- internals --------------------------------------------------------------------------
    def _effective(self, t: float) -> tuple[float, float]:
        if self._stop_latched or t - self._cmd_t > self.stale_after_s:
            return 0.0, 0.0
        return self._v, self._w

    def _advance(self, now_s: float) -> None:
        now_s = float(now_s)
        if not math.isfinite(now_s) or now_s <= self._t:
            return
        if not self._stop_latched and (self._v or self._w):
            moving_until = min(now_s, self._cmd_t + self.stale_after_s)
            if moving_until > self._t:
                self._integrate(self._v, self._w, moving_until - self._t)
        self._t = now_s

    def _integrate(self, v: float, w: float, dt: float) -> None:
        theta = self._theta
        if abs(w) < 1e-9:
            self._x += v * math.cos(theta) * dt
            self._y += v * math.sin(theta) * dt
        else:
            theta_end = theta + w * dt
            self._x += v / w * (math.sin(theta_end) - math.sin(theta))
            self._y -= v / w * (math.cos(theta_end) - math.cos(theta))
        self._theta = _wrap(theta + w * dt)
