"""What the ROS 2 bridge and the simulator node share: topic names, QoS, and how rclpy is started.

rclpy is started on a private :class:`rclpy.context.Context` with **no signal handlers**: rclpy's own
SIGINT/SIGTERM handlers shut the context down before our code runs, and then the zero velocity and
STOP that must follow Ctrl+C can no longer be published. With them off, Ctrl+C is Python's
KeyboardInterrupt in the main thread (SIGTERM is made one by the entry points), the executive
pre-empts the plan, and the stop goes out on a context that is still alive.
"""

from __future__ import annotations

import logging
import os
import re
import threading
from pathlib import Path
from typing import Any

from ..errors import BackendError

__all__ = [
    "NodeOwner",
    "CMD_VEL_TOPIC",
    "HIGH_LEVEL_TOPIC",
    "SIM_POSE_TOPIC",
    "SIM_STATE_TOPIC",
    "MARKER_TOPIC",
    "import_rclpy",
    "init_context",
    "shutdown_context",
    "spin_until_stopped",
    "stop_spinning",
    "strip_ros_args",
    "normalise_namespace",
    "resolve_topic",
    "reliable_qos",
    "DDS_PROFILE_PATH",
]

log = logging.getLogger("pupper_bt")

# Faster heartbeats and announcements for Fast DDS (see the file); used only if the user set none.
DDS_PROFILE_PATH = Path(__file__).with_name("fastdds_profile.xml")
_PROFILE_VARS = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")
_FAST_DDS = ("rmw_fastrtps_cpp", "rmw_fastrtps_dynamic_cpp")

# Relative names: a node namespace (``--namespace pupper2``) puts them under /pupper2/.
CMD_VEL_TOPIC = "cmd_vel"
HIGH_LEVEL_TOPIC = "pupper/high_level_command"
SIM_POSE_TOPIC = "pupper/sim_pose"
SIM_STATE_TOPIC = "pupper/sim_state"
MARKER_TOPIC = "pupper/marker"

_NAME = r"[A-Za-z_][A-Za-z0-9_]*"
_NAMESPACE = re.compile(rf"^{_NAME}(?:/{_NAME})*$")

INSTALL_HINT = (
    "pip install 'pupper_bt[ros2]' (rclpy from PyPI), or use a venv made with "
    "--system-site-packages after `source /opt/ros/jazzy/setup.bash`"
)


def import_rclpy() -> Any:
    """rclpy, or BackendError saying how to install it."""
    try:
        import rclpy
    except ImportError as exc:
        raise BackendError(f"rclpy is not installed ({exc}): {INSTALL_HINT}") from exc
    return rclpy


def use_dds_profile() -> bool:
    """Point Fast DDS at :data:`DDS_PROFILE_PATH` unless the user chose a profile or another RMW.

    Must run before the process's first ROS participant exists (Fast DDS reads the variable once).
    Returns whether the profile is in use.
    """
    if os.environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp") not in _FAST_DDS:
        return False
    chosen = [os.environ[var] for var in _PROFILE_VARS if os.environ.get(var)]
    if chosen:
        return chosen == [str(DDS_PROFILE_PATH)]
    if not DDS_PROFILE_PATH.is_file():
        log.debug("ros2: %s is missing; using Fast DDS defaults", DDS_PROFILE_PATH)
        return False
    os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(DDS_PROFILE_PATH)
    return True


def init_context() -> Any:
    """A fresh rclpy context, initialised without rclpy's signal handlers (see module doc)."""
    use_dds_profile()
    rclpy = import_rclpy()
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions

    context = Context()
    try:
        rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as exc:  # rcl errors: bad ROS_DOMAIN_ID, broken RMW install, ...
        raise BackendError(
            f"cannot start ROS 2 ({type(exc).__name__}: {exc}): check ROS_DOMAIN_ID and "
            f"RMW_IMPLEMENTATION"
        ) from exc
    return context


def shutdown_context(context: Any) -> None:
    """Shut ``context`` down if it still runs; never raises (called from cleanup paths)."""
    try:
        if context is not None and context.ok():
            context.shutdown()
    except Exception:
        pass


def stop_spinning(*, spinning: Any, thread: Any, executor: Any, node: Any, context: Any,
                  who: str) -> None:
    """End a node that spins in its own thread: stop the loop, join it (bounded), shut the
    executor down, destroy the node and the context. Never raises: it runs on cleanup paths, after
    the robot was already told to stop."""
    spinning.clear()
    if thread is not None and thread is not threading.current_thread():
        thread.join(timeout=2.0)
    try:
        if executor is not None:
            executor.shutdown(timeout_sec=1.0)
        if node is not None:
            node.destroy_node()
    except Exception:
        log.debug("%s: teardown error", who, exc_info=True)
    finally:
        shutdown_context(context)


def strip_ros_args(argv: Any) -> list[str]:
    """``argv`` without ``--ros-args ... [--]`` (what ``ros2 run``/``ros2 launch`` append)."""
    out, skipping = [], False
    for arg in argv:
        if arg == "--ros-args":
            skipping = True
        elif skipping and arg == "--":
            skipping = False
        elif not skipping:
            out.append(arg)
    return out


def spin_until_stopped(executor: Any, context: Any, signals: Any) -> None:
    """Spin ``executor`` until ``context`` shuts down or a stop signal (``signals``, a
    StopSignals) arrives. The bounded wait returns to Python often, so Ctrl+C / SIGTERM are seen
    promptly; a signal that lands inside rclpy's C++ (taking a message) comes out as pybind11's
    "Unable to convert call argument" RuntimeError instead of KeyboardInterrupt, and ends it too."""
    try:
        while context.ok():
            executor.spin_once(timeout_sec=0.1)
    except KeyboardInterrupt:
        pass
    except RuntimeError:
        if not signals.interrupted:
            raise


def normalise_namespace(namespace: str | None) -> str:
    """``"pupper2"`` or ``"/pupper2/"`` -> ``"/pupper2"``; ``""``/None -> ``""`` (the lab's topics).

    Raises BackendError for a name ROS would refuse, before any node exists.
    """
    name = (namespace or "").strip().strip("/")
    if not name:
        return ""
    if not _NAMESPACE.match(name):
        raise BackendError(
            f"invalid ROS namespace {namespace!r}: use letters, digits and underscores, "
            f"separated by '/', not starting with a digit (e.g. pupper2)"
        )
    return "/" + name


def resolve_topic(namespace: str, topic: str) -> str:
    """The absolute topic name a node in ``namespace`` uses for ``topic``."""
    if topic.startswith("/"):
        return topic
    return f"{normalise_namespace(namespace)}/{topic}"


def reliable_qos(depth: int = 10) -> Any:
    """Reliable, volatile, keep-last ``depth``: what ``ros2 topic pub`` and most robots use."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    )


class NodeOwner:
    """What every pupper_bt node object shares: it owns at most one rclpy node, made in ``open()``,
    and ``close()`` destroys it (idempotent, so a shutdown path may call it twice)."""

    _node: Any = None

    def close(self) -> None:
        if self._node is not None:
            self._node.destroy_node()
            self._node = None
