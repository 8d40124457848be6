"""The one kinematic model of Pupper, shared by both simulators so they cannot disagree.

The in-process :class:`~pupper_bt.backends.sim.SimBackend` and the ROS 2 simulator node
(``python -m pupper_bt.sim``, ``ros2 run llm_pupper_sim pupper_sim_node``) both feed velocity and
high-level commands into a :class:`KinematicModel` and read :class:`Pose` and :class:`Segment`
back. No ROS here: plain Python on timestamps the caller supplies (read from an injected clock),
so it is unit-tested on a fake clock.

Model, in order of precedence:

* **The postures come from the commands config** (:func:`postures`): every high-level command
  is one, described by its spec, so a config that adds ``LIE_DOWN`` is modelled with no code
  change. A ``held`` posture (SIT, STAND) lasts until the next one; a ``gesture`` (WAVE) lasts
  its ``duration_s`` and then the robot stands again. The robot starts standing (STAND).
* **A posture with ``blocks_motion`` ignores velocity.** The handout does not say what a sitting
  Pupper does with ``/cmd_vel``; the real robot has to stand up before it can walk, so the
  packaged SIT has ``blocks_motion`` and the model does not move while in it. Each such non-zero
  velocity command is counted (``ignored_sitting``, the name kept from when SIT was the only
  such posture: it counts them all) and recorded as an ``ignored`` segment whose ``reason`` is
  the posture's ``state_word``, so the report says "MOVE_FORWARD ignored: sitting" instead of
  pretending the robot walked. STAND first.
* **STOP latches** zero velocity until the next *motion* (a non-zero velocity command that is not
  ignored). Zero velocity commands and posture commands do not release it.
* **Staleness**: a velocity command is good for ``stale_after_s`` (0.5 s) after it arrives; after
  that the robot stands still. A publisher that dies must not leave the robot walking, so a live
  publisher re-sends its command (the ROS bridge does, at 20 Hz).
* **Unicycle**: x, y, theta integrate ``linear_x`` along the heading and ``angular_z`` about z,
  exactly (arc integration, not Euler), so the result does not depend on how often anyone looks.
  Integration is event-exact: a new command first integrates the old one up to its arrival time,
  and a stale command integrates only up to the moment it went stale. theta is wrapped to
  (-pi, pi]; each segment's turn is *not* wrapped (a 4 rad turn reports 4 rad).
* **Postures never move the robot**; a high-level command that is not one of the config's
  (nor STOP) is refused: ``high_level()`` returns False and counts it (``unknown_high_level``),
  and both simulators report it rather than pretend.

**Segments** are what the reports and plots are built from: one per motion (a run of the same
non-zero effective velocity; the bridge's 20 Hz re-sends continue it), per ignored motion and per
high-level command, numbered from 1 in arrival order. Each holds its start and end pose and its
displacement in the *body frame at its start* (``forward_m``, ``left_m``, ``turn_rad``) as well as
in the world frame (``dx_m``, ``dy_m``). The model keeps the last :data:`KEEP_SEGMENTS`; the
counters (:meth:`KinematicModel.counts`) are never truncated.
"""

from __future__ import annotations

import logging
import math
from collections import deque
from dataclasses import asdict, dataclass, replace
from typing import Mapping

from .command_spec import Command
from .postures import IGNORED_MESSAGE, START_POSTURE, Posture, PostureSpec, packaged_postures, postures

__all__ = ["Posture", "PostureSpec", "postures", "START_POSTURE", "Pose", "Segment", "KinematicModel",
           "STALE_AFTER_S", "KEEP_SEGMENTS", "wrap_angle", "body_frame", "motion_names",
           "IGNORED_MESSAGE"]

log = logging.getLogger("pupper_bt")

STALE_AFTER_S = 0.5
KEEP_SEGMENTS = 64    # recent segments kept (a plan has at most 64 commands: config max_commands)
def wrap_angle(theta_rad: float) -> float:
    """Heading in (-pi, pi]: a half turn either way reads +3.14, as ROS tools print it."""
    wrapped = (theta_rad + math.pi) % (2.0 * math.pi) - math.pi
    return math.pi if wrapped <= -math.pi else wrapped


def body_frame(dx_m: float, dy_m: float, theta_rad: float) -> tuple[float, float]:
    """A world displacement as (forward, left) of a robot heading ``theta_rad``."""
    c, s = math.cos(theta_rad), math.sin(theta_rad)
    return c * dx_m + s * dy_m, -s * dx_m + c * dy_m


@dataclass(frozen=True)
class Pose:
    """The robot at one instant.

    ``state`` is what the lab's simulator prints: the posture, or ``STOP`` while a STOP sent after
    the last posture command is latched. ``linear_x_mps``/``angular_z_radps`` are the *effective*
    velocity (zero when stale, stopped or sitting), not the last one commanded. ``blocked`` is
    the posture's ``state_word`` ("sitting") while it blocks motion, else None.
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
    blocked: str | None = None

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


@dataclass(frozen=True)
class Segment:
    """One command as the simulator saw it. ``end_s`` is None while it still runs.

    ``kind`` is ``motion``, ``ignored`` (a motion that did not move the robot: ``reason`` says
    why) or ``high_level``. ``label`` is the command's name when the velocity matches one the
    model was told about (``MOVE_FORWARD``), else ``v=+0.20 w=+0.00``; for high-level commands it
    is the command (``SIT``). Poses are (x_m, y_m, theta_rad) in the world frame.
    """

    index: int
    kind: str
    label: str
    linear_x_mps: float
    angular_z_radps: float
    start_s: float
    end_s: float | None
    start: tuple[float, float, float]
    end: tuple[float, float, float]
    turn_rad: float
    reason: str | None = None

    @property
    def dx_m(self) -> float:
        return self.end[0] - self.start[0]

    @property
    def dy_m(self) -> float:
        return self.end[1] - self.start[1]

    @property
    def forward_m(self) -> float:
        return body_frame(self.dx_m, self.dy_m, self.start[2])[0]

    @property
    def left_m(self) -> float:
        return body_frame(self.dx_m, self.dy_m, self.start[2])[1]

    @property
    def duration_s(self) -> float | None:
        return None if self.end_s is None else self.end_s - self.start_s

    def to_dict(self) -> dict:
        data = asdict(self)
        data.update(start=list(self.start), end=list(self.end), forward_m=self.forward_m,
                    left_m=self.left_m, dx_m=self.dx_m, dy_m=self.dy_m)
        return data

    @classmethod
    def from_dict(cls, data: Mapping) -> "Segment":
        """Back from :meth:`to_dict` (e.g. out of the simulator's JSON state)."""
        return cls(index=int(data["index"]), kind=str(data["kind"]), label=str(data["label"]),
                   linear_x_mps=float(data["linear_x_mps"]),
                   angular_z_radps=float(data["angular_z_radps"]),
                   start_s=float(data["start_s"]),
                   end_s=None if data.get("end_s") is None else float(data["end_s"]),
                   start=tuple(float(v) for v in data["start"]),  # type: ignore[arg-type]
                   end=tuple(float(v) for v in data["end"]),  # type: ignore[arg-type]
                   turn_rad=float(data["turn_rad"]), reason=data.get("reason"))


class KinematicModel:
    """Integrates commands into a :class:`Pose` and :class:`Segment` list. Timestamps are seconds
    on the caller's clock.

    ``motion_names`` maps a (linear_x_mps, angular_z_radps) pair to the command that sends it, to
    label segments (see :func:`motion_names`); ``keep_segments`` (None: all) bounds the history
    :meth:`segments` returns. Not thread-safe: the ROS node calls it from its
    single executor thread, the SimBackend from the tick loop. Timestamps earlier than the last one
    seen are treated as "now" (no going back).
    """

    def __init__(self, *, start_s: float = 0.0, stale_after_s: float = STALE_AFTER_S,
                 postures: Mapping[str, PostureSpec] | None = None,
                 motion_names: Mapping[tuple[float, float], str] | None = None,
                 keep_segments: int | None = KEEP_SEGMENTS) -> None:
        if stale_after_s <= 0:
            raise ValueError("stale_after_s must be positive")
        table = dict(postures) if postures is not None else packaged_postures()
        table.setdefault(START_POSTURE.value, PostureSpec(name=START_POSTURE.value))
        if any(p.gesture_s is not None and p.gesture_s < 0 for p in table.values()):
            raise ValueError("a gesture's length must not be negative")
        self.stale_after_s = stale_after_s
        self.postures: Mapping[str, PostureSpec] = table
        self._names = dict(motion_names or {})
        self._t = float(start_s)
        self._x = self._y = self._theta = 0.0
        self._turned = 0.0  # unwrapped heading, for segment turns
        self._v = self._w = 0.0
        self._cmd_t = float(start_s)
        self._posture = self.postures[START_POSTURE.value]
        self._gesture_until: float | None = None
        self._stop_latched = False
        self._stop_shown = False  # STOP came after the last posture command: show state=STOP
        self._segments: deque[Segment] = deque(maxlen=keep_segments)
        self._open: Segment | None = None       # the motion running now
        self._open_gesture: Segment | None = None  # the gesture (WAVE) running now
        self._ignoring: Segment | None = None   # the motion being ignored now (while sitting)
        self._counts = {"velocity_commands": 0, "nonzero_velocity_commands": 0,
                        "ignored_sitting": 0, "high_level_total": 0, "unknown_high_level": 0,
                        "segments_total": 0}
        self._high_level_counts: dict[str, int] = {}

    # -- inputs -----------------------------------------------------------------------------
    def command_velocity(self, *, linear_x_mps: float, angular_z_radps: float, now_s: float) -> None:
        """A velocity command (a Twist) arriving at ``now_s``. Non-finite values count as zero."""
        self._advance(now_s)
        v, w = float(linear_x_mps), float(angular_z_radps)
        if not (math.isfinite(v) and math.isfinite(w)):
            log.warning("kinematics: non-finite velocity (%r, %r) treated as zero", v, w)
            v, w = 0.0, 0.0
        self._counts["velocity_commands"] += 1
        nonzero = v != 0.0 or w != 0.0
        if nonzero:
            self._counts["nonzero_velocity_commands"] += 1
        if nonzero and self._posture.blocks_motion:
            self._counts["ignored_sitting"] += 1
            self._ignore(v, w, reason=self._posture.state_word)
            v, w = 0.0, 0.0
            nonzero = False
        else:
            self._end_ignored()
        if nonzero and self._stop_latched:
            log.info("kinematics: motion command releases the STOP latch")
            self._stop_latched = False
            self._stop_shown = False
        if (v, w) != self._effective(self._t):
            self._close_motion(self._t)
            if nonzero:
                self._open = self._new_segment("motion", self._label(v, w), v, w, self._t)
        self._v, self._w = v, w
        self._cmd_t = self._t

    @property
    def known(self) -> tuple[str, ...]:
        """The high-level commands this model follows: its postures, then STOP."""
        return (*self.postures, Command.STOP.value)

    def high_level(self, command: str, *, now_s: float) -> bool:
        """A high-level command (one of :attr:`postures`, or STOP) at ``now_s``; False (and
        counted, logged) if it is not one of those: the model cannot say what it does."""
        self._advance(now_s)
        name = str(command).strip().upper()
        if name not in self.known:
            self._counts["unknown_high_level"] += 1
            log.warning("kinematics: ignoring unknown high-level command %r", command)
            return False
        self._counts["high_level_total"] += 1
        self._high_level_counts[name] = self._high_level_counts.get(name, 0) + 1
        self._end_ignored()
        self._end_gesture(self._t)
        posture = self.postures.get(name)
        if posture is None:  # STOP
            self._close_motion(self._t)
            self._stop_latched = True
            self._stop_shown = True
            self._v = self._w = 0.0
        else:
            self._posture = posture
            self._stop_shown = False
            if posture.blocks_motion:
                self._close_motion(self._t)  # sitting down ends a motion where it is
                self._v = self._w = 0.0
        segment = self._new_segment("high_level", name, 0.0, 0.0, self._t)
        if posture is not None and posture.gesture_s:
            self._gesture_until = self._t + posture.gesture_s
            self._open_gesture = segment
        else:
            self._finish(segment, self._t)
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
            state="STOP" if self._stop_shown else self._posture.name,
            posture=Posture(self._posture.name),
            stopped=self._stop_latched,
            linear_x_mps=v,
            angular_z_radps=w,
            time_s=self._t,
            blocked=self._posture.state_word if self._posture.blocks_motion else None,
        )

    def segments(self, *, after: int = 0, now_s: float | None = None) -> list[Segment]:
        """The kept segments numbered above ``after``, in order, as of ``now_s`` (default: the
        last time the model saw); running ones (``end_s`` None) end at that time."""
        if now_s is not None:
            self._advance(now_s)
        live = {s.index: self._snapshot(s) for s in (self._open, self._open_gesture, self._ignoring)
                if s is not None}
        found = []
        for segment in reversed(self._segments):  # numbered in order: stop at the first old one
            if segment.index <= after:
                break
            found.append(live.get(segment.index, segment))
        found.reverse()
        return found

    def last_segment(self) -> Segment | None:
        """The newest segment (as of now), or None."""
        found = self.segments(after=self._counts["segments_total"] - 1)
        return found[-1] if found else None

    def counts(self) -> dict:
        """What arrived so far, never truncated: velocity commands (all, non-zero, ignored while
        sitting), high-level commands (total, per name, unknown), segments."""
        return {**self._counts, "high_level_counts": dict(self._high_level_counts)}

    # -- internals --------------------------------------------------------------------------
    def _label(self, v: float, w: float) -> str:
        return self._names.get((v, w)) or f"v={v:+.2f} w={w:+.2f}"

    def _here(self) -> tuple[float, float, float]:
        return (self._x, self._y, self._theta)

    def _new_segment(self, kind: str, label: str, v: float, w: float, t: float,
                     reason: str | None = None) -> Segment:
        self._counts["segments_total"] += 1
        segment = Segment(index=self._counts["segments_total"], kind=kind, label=label,
                          linear_x_mps=v, angular_z_radps=w, start_s=t, end_s=None,
                          start=self._here(), end=self._here(), turn_rad=self._turned,
                          reason=reason)
        self._segments.append(segment)
        return segment

    def _snapshot(self, segment: Segment, end_s: float | None = None) -> Segment:
        """``segment`` with its end (and turn) as of now; ``turn_rad`` holds the start's
        unwrapped heading while it is open."""
        return replace(segment, end_s=end_s, end=self._here(),
                       turn_rad=self._turned - segment.turn_rad)

    def _finish(self, segment: Segment, end_s: float) -> None:
        done = self._snapshot(segment, end_s)
        for i in range(len(self._segments) - 1, -1, -1):
            if self._segments[i].index == segment.index:
                self._segments[i] = done
                return

    def _close_motion(self, t: float) -> None:
        if self._open is not None:
            self._finish(self._open, t)
            self._open = None

    def _ignore(self, v: float, w: float, *, reason: str) -> None:
        current = self._ignoring
        if current is not None and (current.linear_x_mps, current.angular_z_radps) == (v, w):
            return  # a re-send of the motion already being ignored
        self._end_ignored()
        self._ignoring = self._new_segment("ignored", self._label(v, w), v, w, self._t,
                                           reason=reason)

    def _end_ignored(self) -> None:
        if self._ignoring is not None:
            self._finish(self._ignoring, self._t)
            self._ignoring = None

    def _end_gesture(self, t: float) -> None:
        if self._open_gesture is not None:
            self._finish(self._open_gesture, t)
            self._open_gesture = None
        self._gesture_until = None
        if self._posture.gesture_s is not None:  # the gesture is over (or cut short): standing again
            self._posture = self.postures[START_POSTURE.value]

    def _effective(self, t: float) -> tuple[float, float]:
        if self._stop_latched or t - self._cmd_t > self.stale_after_s:
            return 0.0, 0.0
        return self._v, self._w

    def _advance(self, now_s: float) -> None:
        now_s = float(now_s)
        if not math.isfinite(now_s) or now_s <= self._t:
            return
        if self._gesture_until is not None and self._gesture_until <= now_s:
            self._integrate_to(self._gesture_until)
            self._end_gesture(self._t)
        self._integrate_to(now_s)

    def _integrate_to(self, now_s: float) -> None:
        if now_s <= self._t:
            return
        if not self._stop_latched and (self._v or self._w):
            stale_at = self._cmd_t + self.stale_after_s
            moving_until = min(now_s, stale_at)
            if moving_until > self._t:
                self._integrate(self._v, self._w, moving_until - self._t)
                self._t = moving_until
            if now_s > stale_at:
                self._close_motion(stale_at)  # the publisher went quiet: the motion ended then
                self._v = self._w = 0.0
        self._t = now_s
        if self._ignoring is not None and now_s > self._cmd_t + self.stale_after_s:
            self._finish(self._ignoring, self._cmd_t + self.stale_after_s)
            self._ignoring = None

    def _integrate(self, v: float, w: float, dt: float) -> None:
        theta = self._theta
        if abs(w) < 1e-9:
            self._x += v * math.cos(theta) * dt
            self._y += v * math.sin(theta) * dt
        else:
            theta_end = theta + w * dt
            self._x += v / w * (math.sin(theta_end) - math.sin(theta))
            self._y -= v / w * (math.cos(theta_end) - math.cos(theta))
        self._turned += w * dt
        self._theta = wrap_angle(theta + w * dt)


def motion_names(config) -> dict[tuple[float, float], str]:
    """{(linear_x_mps, angular_z_radps): command name} for a CommandConfig's motions."""
    names = {}
    for name, spec in config.commands.items():
        if spec.kind == "motion":
            names[(spec.linear_x_mps, spec.angular_z_radps)] = str(name)
    return names
