"""The launcher of the ROS 2 simulator and marker nodes: ``python -m pupper_bt.sim``.

It is the composition root (arguments, signals, the executor loop) kept apart from the nodes it
runs, so :mod:`.sim_node` and :mod:`.marker_node` are plain library modules that import neither
each other nor this one. ``ros2 run llm_pupper_sim ...`` (src/llm_pupper_sim) calls
:func:`run_nodes` too.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Sequence

from ..clock import MonotonicClock
from ..errors import PupperError
from ..kinematics import KEEP_SEGMENTS
from ..signals import INTERRUPTED_EXIT_CODE, StopSignals, run_until_stopped
from .runtime import init_context, shutdown_context, spin_until_stopped, strip_ros_args
from .sim_node import PupperSim

__all__ = ["main", "marker_main", "run_nodes"]


def _parse_args(argv: Sequence[str] | None, *, sim: bool, prog: str) -> argparse.Namespace:
    if sim:
        description = ("Pupper ROS 2 simulator: integrates /cmd_vel, follows "
                       "/pupper/high_level_command, publishes /pupper/sim_pose, /pupper/sim_state "
                       "and (with its marker node) /pupper/marker.")
    else:
        description = "Pupper RViz marker node: /pupper/sim_pose in, /pupper/marker out."
    parser = argparse.ArgumentParser(prog=prog, description=description)
    parser.add_argument("--namespace", default="",
                        help="put every topic under /NAMESPACE/ (one of several robots)")
    parser.add_argument("--frame-id", default="odom", help="marker frame (default odom)")
    if sim:
        parser.add_argument("--rate", type=float, default=10.0,
                            help="pose/state publish rate in Hz (default 10)")
        parser.add_argument("--trace", action="store_true",
                            help="print every received message with its receive time")
        parser.add_argument("--no-marker", action="store_true",
                            help="do not run the marker node in this process")
        parser.add_argument("--plot", metavar="FILE", type=Path,
                            help="draw the session's path to FILE (.svg or .png) on exit "
                                 "(pip install 'pupper_bt[plot]')")
    parser.add_argument("--config", metavar="FILE", type=Path, help=(
        "commands_config.json whose high-level commands are the postures modelled, whose motions "
        "name the segments and whose colours the marker draws" if sim
        else "commands_config.json whose colours the marker draws"))
    args = parser.parse_args(strip_ros_args(sys.argv[1:] if argv is None else argv))
    if sim and not (0 < args.rate <= 1000):
        parser.error("--rate must be between 0 and 1000 Hz")
    if sim and args.plot is not None and args.plot.suffix.lower() not in (".svg", ".png"):
        parser.error("--plot FILE must end in .svg or .png")
    return args


def _build(args: argparse.Namespace, *, sim: bool, marker: bool, echo) -> list:
    """The node objects to run (nothing created yet)."""
    from ..commands import load_config
    from ..kinematics import motion_names, postures
    from .marker_node import PupperMarker  # rclpy message types: only when a node is built

    nodes: list = []
    config = load_config(args.config)
    if sim:
        nodes.append(PupperSim(
            clock=MonotonicClock(), namespace=args.namespace, rate_hz=args.rate,
            postures=postures(config), motion_names=motion_names(config), echo=echo, trace=args.trace,
            keep_segments=None if args.plot is not None else KEEP_SEGMENTS))
    if marker:
        nodes.append(PupperMarker(namespace=args.namespace, frame_id=args.frame_id, config=config,
                                  echo=echo))
    return nodes


def run_nodes(argv: Sequence[str] | None, *, sim: bool, marker: bool, prog: str) -> int:
    """Run the simulator and/or the marker node in this process until Ctrl+C or SIGTERM."""
    args = _parse_args(argv, sim=sim, prog=prog)
    marker = marker and not getattr(args, "no_marker", False)
    # rclpy runs without signal handlers (see runtime.py): SIGINT, SIGTERM and SIGHUP end us as
    # Ctrl+C does, even if inherited ignored; later signals must not interrupt the shutdown.
    return run_until_stopped(lambda signals: _run(args, signals, sim=sim, marker=marker),
                             restore=argv is not None)


def _run(args: argparse.Namespace, signals: StopSignals, *, sim: bool, marker: bool) -> int:
    echo = lambda line: print(line, flush=True)  # noqa: E731 - a pipe must see lines at once
    try:
        nodes = _build(args, sim=sim, marker=marker, echo=echo)
        context = init_context()
    except PupperError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    from rclpy.executors import SingleThreadedExecutor

    executor = None
    try:
        executor = SingleThreadedExecutor(context=context)
        for node in nodes:
            executor.add_node(node.open(context))
        for node in nodes:
            echo(node.started_message)
        if sim:
            nodes[0]._on_timer()  # the first pose line and message at once, not one period later
        spin_until_stopped(executor, context, signals)
    except KeyboardInterrupt:  # before spinning began
        pass
    finally:
        signals.begin_stopping()  # a signal burst now is only recorded: rclpy must shut down
        try:
            if executor is not None:
                executor.shutdown(timeout_sec=1.0)
            for node in nodes:
                node.close()
        finally:
            shutdown_context(context)
    code = _plot_session(nodes[0], args.plot) if sim and args.plot is not None else 0
    return INTERRUPTED_EXIT_CODE if signals.interrupted and code == 0 else code


def _plot_session(sim: PupperSim, path: Path) -> int:
    from ..plot import plot_path

    try:
        written = plot_path(sim.model.segments(), path, title="python -m pupper_bt.sim session")
    except PupperError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"plot written to {written}", flush=True)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m pupper_bt.sim``: the simulator and its marker node in one process."""
    return run_nodes(argv, sim=True, marker=True, prog="python -m pupper_bt.sim")


def marker_main(argv: Sequence[str] | None = None) -> int:
    """``ros2 run llm_pupper_sim pupper_marker_node``."""
    return run_nodes(argv, sim=False, marker=True, prog="pupper_marker_node")


if __name__ == "__main__":
    raise SystemExit(main())
