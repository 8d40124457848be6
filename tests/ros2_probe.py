"""A third-process witness for the ROS 2 tests: prints what it hears, one JSON object per line.

``python tests/ros2_probe.py [--namespace NS] [--wire]`` subscribes the simulator's
``pupper/sim_pose`` (Pose2D) and ``pupper/sim_state`` (JSON); with ``--wire`` also, independently
of the simulator, ``cmd_vel`` and ``pupper/high_level_command``. Off by default: a subscriber
there counts as "something listens on /cmd_vel" for the bridge, which could then start before the
simulator has matched. Each line: ``{"t": <CLOCK_MONOTONIC receive time>, "topic":
"pose"|"state"|"cmd_vel"|"high_level", ...}``. It prints ``{"ready": true}`` once the first
simulator state has arrived. SIGINT/SIGTERM end it cleanly.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys

from pupper_bt.clock import MonotonicClock
from pupper_bt.ros2.runtime import (
    CMD_VEL_TOPIC,
    HIGH_LEVEL_TOPIC,
    SIM_POSE_TOPIC,
    SIM_STATE_TOPIC,
    init_context,
    normalise_namespace,
    reliable_qos,
    shutdown_context,
)


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--namespace", default="")
    parser.add_argument("--wire", action="store_true", help="also hear cmd_vel and high-level")
    args = parser.parse_args()
    signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt()))
    from geometry_msgs.msg import Pose2D, Twist
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from std_msgs.msg import String

    clock = MonotonicClock()
    context = init_context()
    node = Node("pupper_probe", namespace=normalise_namespace(args.namespace) or None,
                context=context)
    ready = []

    def emit(topic: str, **data) -> None:
        print(json.dumps({"t": clock.now(), "topic": topic, **data}), flush=True)

    def on_state(msg) -> None:
        emit("state", state=json.loads(msg.data))
        if not ready:
            ready.append(True)
            print(json.dumps({"ready": True}), flush=True)

    qos = reliable_qos(50)
    node.create_subscription(String, SIM_STATE_TOPIC, on_state, qos)
    node.create_subscription(
        Pose2D, SIM_POSE_TOPIC, lambda m: emit("pose", x=m.x, y=m.y, theta=m.theta), qos)
    if args.wire:
        node.create_subscription(
            Twist, CMD_VEL_TOPIC,
            lambda m: emit("cmd_vel", linear_x=m.linear.x, angular_z=m.angular.z), qos)
        node.create_subscription(
            String, HIGH_LEVEL_TOPIC, lambda m: emit("high_level", data=m.data), qos)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        while context.ok():
            executor.spin_once(timeout_sec=0.1)
    except KeyboardInterrupt:
        pass
    finally:
        executor.shutdown(timeout_sec=1.0)
        node.destroy_node()
        shutdown_context(context)
    return 0


if __name__ == "__main__":
    sys.exit(main())
