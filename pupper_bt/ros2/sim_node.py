"""The Pupper ROS 2 simulator node: ``python -m pupper_bt.sim``.

Subscribes (relative to ``--namespace``):

* ``/cmd_vel`` (geometry_msgs/Twist): ``linear.x`` m/s and ``angular.z`` rad/s; the other fields
  are ignored. A Twist older than 0.5 s counts as zero; a sitting robot ignores velocity (see
  :mod:`pupper_bt.kinematics`).
* ``/pupper/high_level_command`` (std_msgs/String): the config's high-level commands (``--config``;
  packaged: SIT, STAND, WAVE, a 2 s gesture, then STAND) and STOP. STOP latches zero velocity
  until the next non-zero Twist; any other string is ignored, said, and counted
  (``unknown_high_level``).

Publishes at ``--rate`` Hz:

* ``/pupper/sim_pose`` (geometry_msgs/Pose2D): x, y in metres, theta in radians in (-pi, pi], in
  the frame the robot started in (x forward, y left, theta counter-clockwise).
* ``/pupper/sim_state`` (std_msgs/String, one JSON object): the pose plus ``state`` (the posture,
  or STOP while latched), ``posture``, ``blocked`` (the posture's state word while it blocks
  motion, e.g. ``sitting``), ``stopped``, the *effective* ``linear_x_mps`` and
  ``angular_z_radps``, ``time_s``; the counts of what arrived since the simulator started, never
  truncated (:meth:`KinematicModel.counts`: ``velocity_commands``, ``nonzero_velocity_commands``,
  ``ignored_sitting``, ``high_level_total``, ``high_level_counts``, ``unknown_high_level``,
  ``segments_total``); ``segments``, the last 64 commands as the simulator saw them (body-frame
  ``forward_m``/``left_m``/``turn_rad`` and world ``dx_m``/``dy_m``, see
  :class:`~pupper_bt.kinematics.Segment`); and, as before, ``twists_received``,
  ``nonzero_twists_received``, ``last_twist``, ``last_twist_s`` and ``high_level_received`` (the
  last 20 names; use ``high_level_total``/``high_level_counts`` to count).

With the marker node (:mod:`pupper_bt.ros2.marker_node`, in this process unless ``--no-marker``)
also ``/pupper/marker`` (visualization_msgs/Marker). It prints the lab's lines
``Pupper ROS2 simulator started.``, ``Listening on /cmd_vel and /pupper/high_level_command.``,
``Pupper RViz marker node started.`` and ``pose x=0.00, y=0.00, theta=0.00, state=STAND``
whenever the state changes, the robot stops, or (while moving) once a second. ``--plot FILE``
draws the path of the whole session when the simulator ends. The physics is
:mod:`pupper_bt.kinematics`, the same model as ``--backend sim``.
"""

from __future__ import annotations

import json
import math
from collections import deque
from typing import Any, Callable

from ..clock import Clock, MonotonicClock, monotonic_from_system_ns
from ..kinematics import IGNORED_MESSAGE, KEEP_SEGMENTS, STALE_AFTER_S, KinematicModel, Pose, PostureSpec
from .runtime import (
    CMD_VEL_TOPIC,
    HIGH_LEVEL_TOPIC,
    SIM_POSE_TOPIC,
    SIM_STATE_TOPIC,
    NodeOwner,
    normalise_namespace,
    reliable_qos,
    resolve_topic,
)

__all__ = ["PupperSim", "STARTED_MESSAGE"]

# Two lines, as the handout shows them.
STARTED_MESSAGE = "Pupper ROS2 simulator started.\nListening on {cmd_vel} and {high_level}."

_PRINT_WHILE_MOVING_S = 1.0


class PupperSim(NodeOwner):
    """The simulator on an rclpy node. Construction does nothing; :meth:`open` creates the node.

    All callbacks run in the one executor thread that spins the node, so the model needs no lock.
    ``echo`` receives each printed line (``print`` from :func:`main`); ``trace`` also echoes every
    received message with its receive time on ``clock`` (used by ``bench/bench_ros2.py``).
    ``postures`` are the high-level commands it models (:func:`kinematics.postures` of the
    config; None: the packaged config's); ``motion_names`` labels segments with command names
    (see :func:`kinematics.motion_names`);
    ``keep_segments=None`` keeps every segment (for ``--plot``).
    """

    def __init__(
        self,
        *,
        clock: Clock,
        namespace: str = "",
        rate_hz: float = 10.0,
        stale_after_s: float = STALE_AFTER_S,
        postures: dict[str, PostureSpec] | None = None,
        motion_names: dict | None = None,
        keep_segments: int | None = KEEP_SEGMENTS,
        echo: Callable[[str], None] | None = print,
        trace: bool = False,
    ) -> None:
        if not (0 < rate_hz <= 1000):
            raise ValueError("rate_hz must be in (0, 1000]")
        self._clock = clock
        self.namespace = normalise_namespace(namespace)
        self.rate_hz = rate_hz
        self._echo = echo
        self._trace = trace
        self.model = KinematicModel(start_s=clock.now(), stale_after_s=stale_after_s,
                                    postures=postures, motion_names=motion_names,
                                    keep_segments=keep_segments)
        self.twists_received = 0
        self.nonzero_twists_received = 0
        self.high_level_received: deque[str] = deque(maxlen=20)
        self.last_twist_s: float | None = None
        self.last_twist: tuple[float, float] | None = None
        self._node: Any = None
        self._msgs: dict[str, Any] = {}
        self._last_printed: Pose | None = None
        self._last_printed_s = -math.inf
        self._announced = 0
        self._segment_cache: dict[int, dict] = {}

    # -- lifecycle --------------------------------------------------------------------------
    @property
    def started_message(self) -> str:
        return STARTED_MESSAGE.format(
            cmd_vel=resolve_topic(self.namespace, CMD_VEL_TOPIC),
            high_level=resolve_topic(self.namespace, HIGH_LEVEL_TOPIC),
        )

    def open(self, context: Any) -> Any:
        """Create the node on ``context`` (subscriptions, publishers, timer); return the node."""
        from geometry_msgs.msg import Pose2D, Twist
        from rclpy.node import Node
        from std_msgs.msg import String

        self._msgs = {"Pose2D": Pose2D, "String": String}
        node = Node("pupper_sim", namespace=self.namespace or None, context=context)
        qos = reliable_qos(10)
        node.create_subscription(Twist, CMD_VEL_TOPIC, self._on_twist, qos)
        node.create_subscription(String, HIGH_LEVEL_TOPIC, self._on_high_level, qos)
        self._pose_pub = node.create_publisher(Pose2D, SIM_POSE_TOPIC, qos)
        self._state_pub = node.create_publisher(String, SIM_STATE_TOPIC, qos)
        node.create_timer(1.0 / self.rate_hz, self._on_timer)
        self._node = node
        return node

    # -- callbacks --------------------------------------------------------------------------
    def _arrival(self, info: Any) -> float:
        """When the sample reached this process: DDS's receive stamp on our clock, if it is
        plausible (within the last second), else now. A callback delayed by a busy CPU then
        does not stretch the motion it ends."""
        now = self._clock.now()
        received_ns = info.get("received_timestamp") if isinstance(info, dict) else None
        if received_ns and isinstance(self._clock, MonotonicClock):
            arrival = monotonic_from_system_ns(received_ns)
            if now - 1.0 < arrival <= now:
                return arrival
        return now

    def _on_twist(self, msg: Any, info: Any) -> None:
        # Two parameters: rclpy then passes the MessageInfo with DDS's receive timestamp.
        now = self._arrival(info)
        v, w = msg.linear.x, msg.angular.z
        self.twists_received += 1
        if v != 0.0 or w != 0.0:
            self.nonzero_twists_received += 1
        self.last_twist_s = now
        self.last_twist = (v, w)
        self.model.command_velocity(linear_x_mps=v, angular_z_radps=w, now_s=now)
        if self._trace:
            self._say(f"recv cmd_vel t={now:.6f} linear_x={v:.3f} angular_z={w:.3f}")
        last = self.model.last_segment()
        if last is not None and last.kind == "ignored" and last.index != self._announced:
            self._announced = last.index  # once per ignored motion, not per re-send
            self._say(IGNORED_MESSAGE.format(reason=last.reason, label=last.label))

    def _on_high_level(self, msg: Any, info: Any) -> None:
        now = self._arrival(info)
        data = str(msg.data)
        self.high_level_received.append(data)
        accepted = self.model.high_level(data, now_s=now)
        if self._trace:
            self._say(f"recv high_level t={now:.6f} data={data}")
        if not accepted:
            self._say(f"ignored unknown high-level command {data[:40]!r} "
                      f"(expected {', '.join(self.model.known)}; a config adds one: --config FILE)")
        self._publish(self.model.pose(now))

    def _on_timer(self) -> None:
        self._publish(self.model.pose(self._clock.now()))

    # -- output -----------------------------------------------------------------------------
    def state_dict(self, pose: Pose) -> dict:
        data = pose.to_dict()
        data.update(self.model.counts())
        data.update(
            segments=self._segment_dicts(),
            twists_received=self.twists_received,
            nonzero_twists_received=self.nonzero_twists_received,
            high_level_received=list(self.high_level_received),
            last_twist_s=self.last_twist_s,
            last_twist=list(self.last_twist) if self.last_twist is not None else None,
        )
        return data

    def _segment_dicts(self) -> list[dict]:
        """The last 64 segments as plain data; a finished one is converted once (10-50 Hz)."""
        out, cache = [], {}
        recent = self.model.counts()["segments_total"] - KEEP_SEGMENTS
        for seg in self.model.segments(after=max(0, recent)):
            data = self._segment_cache.get(seg.index) if seg.end_s is not None else None
            if data is None:
                data = seg.to_dict()
            if seg.end_s is not None:
                cache[seg.index] = data
            out.append(data)
        self._segment_cache = cache
        return out

    def _publish(self, pose: Pose) -> None:
        if self._node is None:
            return
        pose_msg = self._msgs["Pose2D"]()
        pose_msg.x, pose_msg.y, pose_msg.theta = pose.x_m, pose.y_m, pose.theta_rad
        self._pose_pub.publish(pose_msg)
        state_msg = self._msgs["String"]()
        state_msg.data = json.dumps(self.state_dict(pose), separators=(",", ":"))
        self._state_pub.publish(state_msg)
        self._maybe_print(pose)

    def _maybe_print(self, pose: Pose) -> None:
        last = self._last_printed
        if last is not None and pose.line == last.line:
            return
        changed = last is None or pose.state != last.state or pose.moving != last.moving
        if changed or pose.time_s - self._last_printed_s >= _PRINT_WHILE_MOVING_S:
            self._say(pose.line)
            self._last_printed = pose
            self._last_printed_s = pose.time_s

    def _say(self, line: str) -> None:
        if self._echo is not None:
            self._echo(line)
