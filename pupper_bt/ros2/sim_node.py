"""The Pupper ROS 2 simulator node: ``python -m pupper_bt.sim``.

Subscribes (relative to ``--namespace``):

* ``/cmd_vel`` (geometry_msgs/Twist): ``linear.x`` m/s and ``angular.z`` rad/s; the other fields
  are ignored. A Twist older than 0.5 s counts as zero.
* ``/pupper/high_level_command`` (std_msgs/String): SIT, STAND, WAVE, STOP. STOP latches zero
  velocity until the next non-zero Twist.

Publishes at ``--rate`` Hz:

* ``/pupper/sim_pose`` (geometry_msgs/Pose2D): x, y in metres, theta in radians, in the frame the
  robot started in (x forward, y left, theta counter-clockwise).
* ``/pupper/sim_state`` (std_msgs/String, one JSON object): the pose plus ``state`` (STAND, SIT,
  WAVE, or STOP while latched), ``posture``, ``stopped``, the *effective* ``linear_x_mps`` and
  ``angular_z_radps``, ``time_s`` (when it was computed), and what was received:
  ``twists_received``, ``nonzero_twists_received``, ``last_twist`` ([linear.x, angular.z]),
  ``last_twist_s``, ``high_level_received`` (the last 20).
* ``/pupper/marker`` (visualization_msgs/Marker): an arrow at the pose, coloured by state, for RViz.

It prints ``Pupper ROS2 simulator started. Listening on /cmd_vel and /pupper/high_level_command.``
and lines like ``pose x=0.00, y=0.00, theta=0.00, state=STAND`` whenever the state changes, the
robot stops, or (while moving) once a second. The physics is :mod:`pupper_bt.kinematics`, the same
model as ``--backend sim``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections import deque
from typing import Any, Callable, Sequence

from ..clock import Clock, MonotonicClock, monotonic_from_system_ns
from ..errors import PupperError
from ..kinematics import STALE_AFTER_S, KinematicModel, Pose
from ..signals import INTERRUPTED_EXIT_CODE, StopSignals
from .runtime import (
    CMD_VEL_TOPIC,
    HIGH_LEVEL_TOPIC,
    MARKER_TOPIC,
    SIM_POSE_TOPIC,
    SIM_STATE_TOPIC,
    init_context,
    normalise_namespace,
    reliable_qos,
    resolve_topic,
    shutdown_context,
)

__all__ = ["PupperSim", "main", "STARTED_MESSAGE"]

STARTED_MESSAGE = "Pupper ROS2 simulator started. Listening on {cmd_vel} and {high_level}."

_STATE_COLOURS = {  # RGBA for the marker
    "STAND": (0.1, 0.8, 0.1, 1.0),
    "SIT": (0.1, 0.4, 1.0, 1.0),
    "WAVE": (1.0, 0.8, 0.0, 1.0),
    "STOP": (0.9, 0.1, 0.1, 1.0),
}
_PRINT_WHILE_MOVING_S = 1.0


class PupperSim:
    """The simulator on an rclpy node. Construction does nothing; :meth:`open` creates the node.

    All callbacks run in the one executor thread that spins the node, so the model needs no lock.
    ``echo`` receives each printed line (``print`` from :func:`main`); ``trace`` also echoes every
    received message with its receive time on ``clock`` (used by ``bench/bench_ros2.py``).
    """

    def __init__(
        self,
        *,
        clock: Clock,
        namespace: str = "",
        rate_hz: float = 10.0,
        stale_after_s: float = STALE_AFTER_S,
        frame_id: str = "odom",
        echo: Callable[[str], None] | None = print,
        trace: bool = False,
    ) -> None:
        if not (0 < rate_hz <= 1000):
            raise ValueError("rate_hz must be in (0, 1000]")
        self._clock = clock
        self.namespace = normalise_namespace(namespace)
        self.rate_hz = rate_hz
        self.frame_id = frame_id
        self._echo = echo
        self._trace = trace
        self.model = KinematicModel(start_s=clock.now(), stale_after_s=stale_after_s)
        self.twists_received = 0
        self.nonzero_twists_received = 0
        self.high_level_received: deque[str] = deque(maxlen=20)
        self.last_twist_s: float | None = None
        self.last_twist: tuple[float, float] | None = None
        self._node: Any = None
        self._msgs: dict[str, Any] = {}
        self._last_printed: Pose | None = None
        self._last_printed_s = -math.inf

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
        from visualization_msgs.msg import Marker

        self._msgs = {"Pose2D": Pose2D, "String": String, "Marker": Marker}
        node = Node("pupper_sim", namespace=self.namespace or None, context=context)
        qos = reliable_qos(10)
        node.create_subscription(Twist, CMD_VEL_TOPIC, self._on_twist, qos)
        node.create_subscription(String, HIGH_LEVEL_TOPIC, self._on_high_level, qos)
        self._pose_pub = node.create_publisher(Pose2D, SIM_POSE_TOPIC, qos)
        self._state_pub = node.create_publisher(String, SIM_STATE_TOPIC, qos)
        self._marker_pub = node.create_publisher(Marker, MARKER_TOPIC, qos)
        node.create_timer(1.0 / self.rate_hz, self._on_timer)
        self._node = node
        return node

    def close(self) -> None:
        if self._node is not None:
            self._node.destroy_node()
            self._node = None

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

    def _on_high_level(self, msg: Any, info: Any) -> None:
        now = self._arrival(info)
        data = str(msg.data)
        self.high_level_received.append(data)
        accepted = self.model.high_level(data, now_s=now)
        if self._trace:
            self._say(f"recv high_level t={now:.6f} data={data}")
        if not accepted:
            self._say(f"ignored unknown high-level command {data[:40]!r} "
                      f"(expected SIT, STAND, WAVE or STOP)")
        self._publish(self.model.pose(now))

    def _on_timer(self) -> None:
        self._publish(self.model.pose(self._clock.now()))

    # -- output -----------------------------------------------------------------------------
    def state_dict(self, pose: Pose) -> dict:
        data = pose.to_dict()
        data.update(
            twists_received=self.twists_received,
            nonzero_twists_received=self.nonzero_twists_received,
            high_level_received=list(self.high_level_received),
            last_twist_s=self.last_twist_s,
            last_twist=list(self.last_twist) if self.last_twist is not None else None,
        )
        return data

    def _publish(self, pose: Pose) -> None:
        if self._node is None:
            return
        pose_msg = self._msgs["Pose2D"]()
        pose_msg.x, pose_msg.y, pose_msg.theta = pose.x_m, pose.y_m, pose.theta_rad
        self._pose_pub.publish(pose_msg)
        state_msg = self._msgs["String"]()
        state_msg.data = json.dumps(self.state_dict(pose), separators=(",", ":"))
        self._state_pub.publish(state_msg)
        self._marker_pub.publish(self._marker(pose))
        self._maybe_print(pose)

    def _marker(self, pose: Pose) -> Any:
        marker = self._msgs["Marker"]()
        marker.header.frame_id = self.frame_id
        marker.header.stamp = self._node.get_clock().now().to_msg()
        marker.ns = "pupper"
        marker.id = 0
        marker.type = marker.ARROW
        marker.action = marker.ADD
        marker.pose.position.x = pose.x_m
        marker.pose.position.y = pose.y_m
        marker.pose.orientation.z = math.sin(pose.theta_rad / 2.0)
        marker.pose.orientation.w = math.cos(pose.theta_rad / 2.0)
        marker.scale.x, marker.scale.y, marker.scale.z = 0.30, 0.08, 0.08
        r, g, b, a = _STATE_COLOURS.get(pose.state, (0.5, 0.5, 0.5, 1.0))
        marker.color.r, marker.color.g, marker.color.b, marker.color.a = r, g, b, a
        return marker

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


def _parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m pupper_bt.sim",
        description="Pupper ROS 2 simulator: integrates /cmd_vel, follows "
                    "/pupper/high_level_command, publishes /pupper/sim_pose, /pupper/sim_state "
                    "and /pupper/marker.",
    )
    parser.add_argument("--namespace", default="",
                        help="put every topic under /NAMESPACE/ (one of several robots)")
    parser.add_argument("--rate", type=float, default=10.0,
                        help="pose/state/marker publish rate in Hz (default 10)")
    parser.add_argument("--frame-id", default="odom", help="marker frame (default odom)")
    parser.add_argument("--trace", action="store_true",
                        help="print every received message with its receive time")
    args = parser.parse_args(argv)
    if not (0 < args.rate <= 1000):
        parser.error("--rate must be between 0 and 1000 Hz")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    args = _parse_args(argv)
    # rclpy runs without signal handlers (see runtime.py): SIGINT, SIGTERM and SIGHUP end us as
    # Ctrl+C does, even if inherited ignored; later signals must not interrupt the shutdown.
    signals = StopSignals().install()
    try:
        return _run(args, signals)
    except KeyboardInterrupt:  # before the node existed
        return INTERRUPTED_EXIT_CODE
    finally:
        if argv is not None:
            signals.restore()
        else:
            signals.ignore()  # exiting: finalization must not be killed by a late signal


def _run(args: argparse.Namespace, signals: StopSignals) -> int:
    echo = lambda line: print(line, flush=True)  # noqa: E731 - a pipe must see lines at once
    try:
        sim = PupperSim(clock=MonotonicClock(), namespace=args.namespace, rate_hz=args.rate,
                        frame_id=args.frame_id, echo=echo, trace=args.trace)
        context = init_context()
    except PupperError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    from rclpy.executors import SingleThreadedExecutor

    executor = None
    try:
        node = sim.open(context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        echo(sim.started_message)
        sim._on_timer()  # the first pose line and message at once, not one period later
        while context.ok():
            # A bounded wait returns to Python often, so Ctrl+C / SIGTERM are seen promptly.
            executor.spin_once(timeout_sec=0.1)
    except KeyboardInterrupt:
        pass
    finally:
        signals.begin_stopping()  # a signal burst now is only recorded: rclpy must shut down
        try:
            if executor is not None:
                executor.shutdown(timeout_sec=1.0)
            sim.close()
        finally:
            shutdown_context(context)
    return INTERRUPTED_EXIT_CODE if signals.interrupted else 0
