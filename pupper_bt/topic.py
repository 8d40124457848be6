"""``python -m pupper_bt.topic``: the lab's ``ros2 topic`` commands without a ROS install.

The PyPI rclpy has no ``ros2`` command line, so this gives the subcommands the handout uses, with
``ros2 topic``'s own syntax::

    python -m pupper_bt.topic list [-t]
    python -m pupper_bt.topic pub --rate 10 /cmd_vel geometry_msgs/msg/Twist \\
        "{linear: {x: 0.2, y: 0.0, z: 0.0}, angular: {x: 0.0, y: 0.0, z: 0.0}}"
    python -m pupper_bt.topic pub --once /pupper/high_level_command std_msgs/msg/String "{data: 'SIT'}"
    python -m pupper_bt.topic echo /pupper/sim_pose [--once]

``pub`` publishes at ``--rate`` Hz (default 1, as ``ros2 topic pub``) until Ctrl+C, or ``--once``,
or ``--times N``; like ``ros2 topic pub`` it prints ``publishing #N: <message>``, and with
``--once``/``--times`` it first waits (up to ``--wait-s``, default 5) for a subscriber, so the
message is not lost. The message is YAML, set field by field through the message's field types
(:mod:`pupper_bt.ros2.topic_msg`). ``echo`` prints each message as YAML followed by ``---``.
``list`` waits ``--spin-time`` seconds (1.5) for discovery, and on while the list still changes
(up to 5 s), and prints every topic, sorted. Bad input
(an unknown type, field or value, malformed YAML, a topic with no publisher) is one line on
stderr and exit code 2. QoS is reliable, volatile, depth 10, matching the simulator and bridge.
"""

from __future__ import annotations

import argparse
import signal
import sys
from typing import Any, Sequence

from .errors import PupperError

__all__ = ["main", "build_arg_parser"]


def build_arg_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m pupper_bt.topic",
                                description="ros2 topic list / echo / pub, for the lab's topics, "
                                            "on the PyPI rclpy")
    sub = p.add_subparsers(dest="verb", required=True, metavar="{list,echo,pub}")
    lst = sub.add_parser("list", help="print the topics that exist now")
    lst.add_argument("-t", "--show-types", action="store_true", help="also print each type")
    lst.add_argument("--spin-time", type=float, default=1.5,
                     help="seconds to wait for discovery, then on while it changes (default 1.5)")
    echo = sub.add_parser("echo", help="print the messages on a topic")
    echo.add_argument("topic_name")
    echo.add_argument("message_type", nargs="?", help="e.g. geometry_msgs/msg/Pose2D "
                                                      "(default: the type its publishers use)")
    echo.add_argument("--once", action="store_true", help="print one message and exit")
    echo.add_argument("--wait-s", type=float, default=5.0,
                      help="how long to wait for a publisher to appear (default 5)")
    pub = sub.add_parser("pub", help="publish a message")
    pub.add_argument("topic_name")
    pub.add_argument("message_type", help="e.g. geometry_msgs/msg/Twist")
    pub.add_argument("values", nargs="?", default="", help="the message as YAML, "
                                                            "e.g. \"{data: 'SIT'}\"")
    pub.add_argument("-r", "--rate", type=float, default=1.0, help="Hz (default 1)")
    pub.add_argument("-1", "--once", action="store_true", help="publish one message and exit")
    pub.add_argument("-t", "--times", type=int, default=0, help="publish N messages and exit")
    pub.add_argument("--wait-s", type=float, default=5.0,
                     help="with --once/--times: wait this long for a subscriber (default 5)")
    return p


def _raise_interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


class _Session:
    """One rclpy context + node + executor, torn down on exit whatever happens."""

    def __init__(self) -> None:
        self.context = self.node = self.executor = None

    def __enter__(self) -> "_Session":
        from .ros2.runtime import init_context

        self.context = init_context()
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node

        self.node = Node("pupper_bt_topic", context=self.context, start_parameter_services=False)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        return self

    def spin_for(self, seconds: float, until=None) -> bool:
        """Spin up to ``seconds`` on the node's clock; True as soon as ``until()`` holds."""
        clock = self.node.get_clock()
        end = clock.now().nanoseconds + int(seconds * 1e9)
        while self.context.ok():
            if until is not None and until():
                return True
            if clock.now().nanoseconds >= end:
                return until is None
            self.executor.spin_once(timeout_sec=0.05)
        return False

    def __exit__(self, *exc: Any) -> None:
        from .ros2.runtime import shutdown_context

        try:
            if self.executor is not None:
                self.executor.shutdown(timeout_sec=1.0)
            if self.node is not None:
                self.node.destroy_node()
        finally:
            shutdown_context(self.context)


def _list(args: argparse.Namespace) -> int:
    with _Session() as s:
        # Discovery trickles in per participant: wait --spin-time, then on while the list still
        # changes (each change buys 0.5 s more), for at most 5 s in all.
        s.spin_for(max(0.0, args.spin_time))
        topics = sorted(s.node.get_topic_names_and_types())
        for _ in range(int(max(0.0, 5.0 - args.spin_time) / 0.5)):
            s.spin_for(0.5)
            latest = sorted(s.node.get_topic_names_and_types())
            if latest == topics:
                break
            topics = latest
    for name, types in topics:
        print(f"{name} [{', '.join(types)}]" if args.show_types else name, flush=True)
    return 0


def _publisher_type(s: _Session, topic: str, wait_s: float) -> str:
    found: list[str] = []

    def known() -> bool:
        for name, types in s.node.get_topic_names_and_types():
            if name == topic and types and s.node.count_publishers(topic) > 0:
                found.append(types[0])
                return True
        return False

    if not s.spin_for(wait_s, known):
        raise PupperError(f"no publisher on {topic} after {wait_s:g} s: is the simulator "
                          f"running (python -m pupper_bt.sim)? Or name the type: echo {topic} TYPE")
    return found[0]


def _echo(args: argparse.Namespace) -> int:
    from .ros2.runtime import reliable_qos
    from .ros2.topic_msg import message_class, message_to_yaml

    cls = message_class(args.message_type) if args.message_type else None
    with _Session() as s:
        if cls is None:
            cls = message_class(_publisher_type(s, args.topic_name, args.wait_s))
        got: list[Any] = []

        def on_msg(msg: Any) -> None:
            got.append(msg)
            print(message_to_yaml(msg) + "\n---", flush=True)

        s.node.create_subscription(cls, args.topic_name, on_msg, reliable_qos(10))
        while s.context.ok() and not (args.once and got):
            s.executor.spin_once(timeout_sec=0.1)
    return 0


def _pub(args: argparse.Namespace) -> int:
    from .ros2.runtime import reliable_qos
    from .ros2.topic_msg import fill_message, message_class, parse_values

    if not (0 < args.rate <= 1000):
        raise PupperError("--rate must be between 0 and 1000 Hz")
    if args.times < 0:
        raise PupperError("--times must be 0 (forever) or more")
    cls = message_class(args.message_type)
    msg = fill_message(cls(), parse_values(args.values))   # bad input fails before ROS starts
    limit = 1 if args.once else args.times
    with _Session() as s:
        publisher = s.node.create_publisher(cls, args.topic_name, reliable_qos(10))
        if limit and not s.spin_for(args.wait_s, lambda: publisher.get_subscription_count() > 0):
            print(f"warning: nothing subscribes to {args.topic_name} after {args.wait_s:g} s; "
                  f"publishing anyway", file=sys.stderr, flush=True)
        print("publisher: beginning loop", flush=True)
        sent = [0]

        def publish() -> None:
            if limit and sent[0] >= limit:
                return
            sent[0] += 1
            print(f"publishing #{sent[0]}: {msg!r}\n", flush=True)
            publisher.publish(msg)

        publish()
        s.node.create_timer(1.0 / args.rate, publish)
        while s.context.ok() and not (limit and sent[0] >= limit):
            s.executor.spin_once(timeout_sec=0.1)
        if limit:
            from rclpy.duration import Duration

            publisher.wait_for_all_acked(Duration(seconds=2.0))  # reliable: delivered, then exit
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    args = build_arg_parser().parse_args(argv)
    signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        return {"list": _list, "echo": _echo, "pub": _pub}[args.verb](args)
    except KeyboardInterrupt:
        return 0   # Ctrl+C is how `ros2 topic pub --rate` / `echo` end
    except PupperError as exc:
        print(f"error: {exc}", file=sys.stderr, flush=True)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
