"""The RViz marker node: ``/pupper/sim_pose`` in, ``/pupper/marker`` out.

A separate node, as in the lab's package (``ros2 run llm_pupper_sim pupper_marker_node``), so the
simulator never waits on visualisation. It subscribes (relative to ``--namespace``)
``/pupper/sim_pose`` (geometry_msgs/Pose2D) and ``/pupper/sim_state`` (std_msgs/String, JSON; only
for the colour of the state) and publishes, for every pose, ``/pupper/marker``
(visualization_msgs/Marker): an arrow at the pose in ``--frame-id`` (default ``odom``) in the
colour the commands config gives the state (``colour``; packaged: green standing, blue sitting,
yellow waving, red stopped; a config-added posture without one gets a colour derived from its
name, see ``CommandConfig.colour``). It prints ``Pupper RViz marker node started.``

``python -m pupper_bt.sim`` runs this node in the simulator's process (``--no-marker`` to leave
it out); the lab package's launch file starts it as its own process.
"""

from __future__ import annotations

import json
import math
from typing import Any, Callable

from .runtime import (MARKER_TOPIC, SIM_POSE_TOPIC, SIM_STATE_TOPIC, NodeOwner, normalise_namespace,
                      reliable_qos)

__all__ = ["PupperMarker", "MARKER_STARTED_MESSAGE", "rgba"]

MARKER_STARTED_MESSAGE = "Pupper RViz marker node started."


def rgba(colour: str) -> tuple[float, float, float, float]:
    """``#rrggbb`` as the (r, g, b, a) floats a Marker carries, opaque."""
    return (*(int(colour[i:i + 2], 16) / 255.0 for i in (1, 3, 5)), 1.0)  # type: ignore[return-value]


class PupperMarker(NodeOwner):
    """Turns poses into RViz markers. Construction does nothing; :meth:`open` creates the node."""

    def __init__(self, *, namespace: str = "", frame_id: str = "odom", config: Any = None,
                 echo: Callable[[str], None] | None = print) -> None:
        if config is None:
            from ..commands import load_config

            config = load_config()
        self._config = config  # the CommandConfig whose colours the states are drawn in
        self.namespace = normalise_namespace(namespace)
        self.frame_id = frame_id
        self._echo = echo
        self.state = "STAND"
        self.markers_published = 0
        self._node: Any = None
        self._marker_type: Any = None
        self._pub: Any = None

    @property
    def started_message(self) -> str:
        return MARKER_STARTED_MESSAGE

    def open(self, context: Any) -> Any:
        """Create the node on ``context``; return it."""
        from geometry_msgs.msg import Pose2D
        from rclpy.node import Node
        from std_msgs.msg import String
        from visualization_msgs.msg import Marker

        self._marker_type = Marker
        node = Node("pupper_marker", namespace=self.namespace or None, context=context)
        qos = reliable_qos(10)
        node.create_subscription(Pose2D, SIM_POSE_TOPIC, self._on_pose, qos)
        node.create_subscription(String, SIM_STATE_TOPIC, self._on_state, qos)
        self._pub = node.create_publisher(Marker, MARKER_TOPIC, qos)
        self._node = node
        return node

    def _on_state(self, msg: Any) -> None:
        try:
            state = json.loads(msg.data).get("state")
        except (ValueError, AttributeError):
            return
        if isinstance(state, str):
            self.state = state

    def _on_pose(self, msg: Any) -> None:
        if self._node is None:
            return
        self._pub.publish(self.marker(msg.x, msg.y, msg.theta))
        self.markers_published += 1

    def marker(self, x_m: float, y_m: float, theta_rad: float) -> Any:
        marker = self._marker_type()
        marker.header.frame_id = self.frame_id
        marker.header.stamp = self._node.get_clock().now().to_msg()
        marker.ns = "pupper"
        marker.id = 0
        marker.type = marker.ARROW
        marker.action = marker.ADD
        marker.pose.position.x = float(x_m)
        marker.pose.position.y = float(y_m)
        marker.pose.orientation.z = math.sin(theta_rad / 2.0)
        marker.pose.orientation.w = math.cos(theta_rad / 2.0)
        marker.scale.x, marker.scale.y, marker.scale.z = 0.30, 0.08, 0.08
        r, g, b, a = rgba(self._config.colour(self.state))
        marker.color.r, marker.color.g, marker.color.b, marker.color.a = r, g, b, a
        return marker
