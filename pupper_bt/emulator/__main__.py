"""``python -m pupper_bt.emulator``: the stock Pupper v3's ROS 2 interface in one process.

It prints one line per event (service calls, controller phases, mux source changes, animations,
e-stops) and a ``pose ...`` line when the legs change or, while moving, every ``--pose-every-ms``;
the full state is on ``/pupper_emulator/state`` (std_msgs/String, JSON). Ctrl+C or SIGTERM ends it.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Sequence

from ..clock import MonotonicClock
from ..errors import PupperError
from ..ros2.runtime import init_context, shutdown_context, spin_until_stopped, strip_ros_args
from ..signals import INTERRUPTED_EXIT_CODE, StopSignals, run_until_stopped
from .animation import load_animations
from .node import EmulatorNodes
from .profile import ANIMATIONS_DIR, load_profile
from .robot import EmulatedRobot

PROG = "python -m pupper_bt.emulator"


def _positive(text: str) -> float:
    value = float(text)
    if not 0 < value <= 1000:
        raise argparse.ArgumentTypeError("must be between 0 and 1000")
    return value


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog=PROG, description=(
        "Emulate the stock Pupper v3's ROS 2 interface: cmd_vel_mux, neural_controller, "
        "controller_manager's switch/list services, the animation node, /emergency_stop, the "
        "IMU and joint states."))
    parser.add_argument("--no-mux", action="store_true",
                        help="the course's lab layout: no cmd_vel_mux (teleop publishes /cmd_vel) "
                             "and neural_controller active from the start")
    parser.add_argument("--config", type=Path, metavar="FILE",
                        help="commands_config.json whose robots.pupper-v3 section names the "
                             "topics, services and layout")
    parser.add_argument("--animations", type=Path, metavar="DIR",
                        help=f"directory of animation CSVs (default: {ANIMATIONS_DIR.name}/ in "
                             f"the package; the robot's are in animation_controller_py)")
    parser.add_argument("--imu-rate", type=_positive, metavar="HZ",
                        help="IMU publish rate (default 100; the robot publishes 260)")
    parser.add_argument("--joint-states-rate", type=_positive, metavar="HZ",
                        help="/joint_states publish rate (default 50; the robot publishes 260)")
    parser.add_argument("--state-rate", type=_positive, metavar="HZ",
                        help="/pupper_emulator/state publish rate (default 20)")
    parser.add_argument("--pose-every-ms", type=float, default=1000.0, metavar="MS",
                        help="while moving, print the pose this often (default 1000)")
    return parser.parse_args(strip_ros_args(sys.argv[1:] if argv is None else argv))


def build(args: argparse.Namespace, *, echo) -> EmulatorNodes:
    """The robot and its nodes (nothing on ROS yet); PupperError for a bad config."""
    profile = load_profile(args.config).with_options(
        layout="no-mux" if args.no_mux else None, animations_dir=args.animations,
        imu_hz=args.imu_rate, joint_states_hz=args.joint_states_rate, state_hz=args.state_rate)
    animations = load_animations(profile.animations_dir, profile.joints)
    clock = MonotonicClock()
    robot = EmulatedRobot(profile=profile, animations=animations, now_s=clock.now())
    return EmulatorNodes(robot=robot, clock=clock, echo=echo,
                         pose_every_s=max(args.pose_every_ms, 1.0) / 1000.0)


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    return run_until_stopped(lambda signals: _run(args, signals), restore=argv is not None)


def _run(args: argparse.Namespace, signals: StopSignals) -> int:
    echo = lambda line: print(line, flush=True)  # noqa: E731 - a pipe must see lines at once
    context = None
    try:
        nodes = build(args, echo=echo)
        context = init_context()
        from rclpy.executors import SingleThreadedExecutor

        executor = SingleThreadedExecutor(context=context)
        for node in nodes.open(context):
            executor.add_node(node)
    except PupperError as exc:
        shutdown_context(context)
        print(f"error: {exc}", file=sys.stderr)
        return 2
    try:
        echo(nodes.started_message)
        nodes.start()
        spin_until_stopped(executor, context, signals)
    except KeyboardInterrupt:  # before spinning began
        pass
    finally:
        signals.begin_stopping()
        try:
            executor.shutdown(timeout_sec=1.0)
            nodes.close()
        finally:
            shutdown_context(context)
    return INTERRUPTED_EXIT_CODE if signals.interrupted else 0


if __name__ == "__main__":
    sys.exit(main())
