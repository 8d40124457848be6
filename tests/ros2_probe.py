"""A third-process witness for the ROS 2 tests: prints what it hears, one JSON object per line.

``python tests/ros2_probe.py [--namespace NS]`` subscribes the simulator's ``pupper/sim_state`` and,
independently of the simulator, ``cmd_vel`` and ``pupper/high_level_command``. Each line:
``{"t": <CLOCK_MONOTONIC receive time>, "topic": "state"|"cmd_vel"|"high_level", ...}``. It prints
``{"ready": true}`` once the first simulator state has arrived. SIGINT/SIGTERM end it cleanly.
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
    SIM_STATE_TOPIC,
    init_context,
    normalise_namespace,
    reliable_qos,
    shutdown_context,
)


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--namespace", default="")
    args = parser.parse_args()
    signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt()))
    from geometry_msgs.msg import Twist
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
