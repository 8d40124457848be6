"""The rclpy side of the Pupper v3 backend: one node on a private context, spun in its own thread.

:class:`RobotLink` owns the publishers (Twist on the profile's motion topic, the animation name,
``/emergency_stop``), the controller_manager service clients and the subscriptions that tell what
the robot is doing (``/cmd_vel_mux/active_source``, ``/emergency_stop`` from anyone, the IMU). Its
methods never block except :meth:`open` and :meth:`wait_for_robot` (called from ``connect()``):
a service call returns a :class:`Pending` the backend polls on the next tick.

The Twist is re-published from the node thread at the profile's ``publish_hz`` while a motion
runs, then zeros for :data:`ZERO_HOLD_S`, then nothing: in the mux layout the mux drops our input
0.5 s after the last message (and zeroes the robot if we die), and leaves ``/cmd_vel`` to the
joystick or person-following when we are idle.
"""

from __future__ import annotations

import logging
import os
import threading
from dataclasses import dataclass
from typing import Any

from ..clock import Clock, MonotonicClock
from ..errors import BackendError
from ..robot_profile import RobotProfile
from .interfaces import controller_manager_srv
from .node_thread import NodeThread
from .runtime import import_rclpy, reliable_qos

__all__ = ["RobotLink", "Pending", "Observation", "NOT_VISIBLE_MESSAGE", "ZERO_HOLD_S"]

log = logging.getLogger("pupper_bt")

#: After a motion, zeros are kept up this long (the mux forwards them) before we fall silent.
ZERO_HOLD_S = 0.3
_TIMER_PERIOD_S = 0.01

NOT_VISIBLE_MESSAGE = (
    "no Pupper v3 visible on ROS_DOMAIN_ID={domain}: {what} within {timeout:g} s. On the robot, "
    "run pupper_bt in a venv over the system ROS 2 Jazzy; from a laptop, set ROS_LOCALHOST_ONLY=0 "
    "in the robot's service files and use the robot's ROS_DOMAIN_ID (see README 'On the real robot')"
)


@dataclass(frozen=True)
class Observation:
    """What the robot last said, read by the backend on each tick (times on the link's clock)."""

    active_source: str | None
    active_source_at: float | None
    publishing_since: float | None
    estops: int
    imu_at: float | None
    imu_count: int
    motion_listeners: int
    animation_listeners: int


class Pending:
    """A service call in flight: ``done()``, then ``result()`` (None if it failed: see ``error``)."""

    def __init__(self, future: Any, *, kind: str, issued_at: float, convert) -> None:
        self._future = future
        self.kind = kind
        self.issued_at = issued_at
        self._convert = convert
        self.error: str | None = None

    def done(self) -> bool:
        return self._future.done()

    def result(self) -> Any:
        try:
            return self._convert(self._future.result())
        except Exception as exc:  # the service died mid-call, the context went down
            self.error = f"{type(exc).__name__}: {exc}"
            return None


def _controller_states(response: Any) -> dict[str, str]:
    return {c.name: c.state for c in response.controller}


def _switch_answer(response: Any) -> tuple[bool, str]:
    return bool(response.ok), str(getattr(response, "message", ""))


class RobotLink:
    """The robot's ROS 2 interface, for :class:`~pupper_bt.backends.pupper_v3.PupperV3Backend`."""

    def __init__(self, *, clock: Clock, profile: RobotProfile, node_name: str = "pupper_bt_robot") -> None:
        self._clock = clock
        self.profile = profile
        self._lock = threading.Lock()
        self._twist: tuple[float, float] | None = None
        self._zero_until: float | None = None
        self._last_sent = -1e9
        self._publishing_since: float | None = None
        self._ros = NodeThread(node_name=node_name, who="pupper-v3", spin_timeout_s=0.05)
        self._types: dict[str, Any] = {}
        self._pubs: dict[str, Any] = {}
        self._clients: dict[str, Any] = {}
        self._active_source: str | None = None
        self._active_source_at: float | None = None
        self._estops = 0
        self._imu_at: float | None = None
        self._imu_count = 0
        self.twists_published = 0
        self.animations_published: list[str] = []

    # -- lifecycle --------------------------------------------------------------------------
    @property
    def is_open(self) -> bool:
        return self._ros.is_open

    @property
    def alive(self) -> bool:
        return self._ros.alive

    def open(self) -> None:
        if self._ros.is_open:
            return
        import_rclpy()
        srv = controller_manager_srv()  # the system's, or the project's colcon build
        ListControllers, SwitchController = srv.ListControllers, srv.SwitchController
        from geometry_msgs.msg import Twist
        from rclpy.qos import qos_profile_sensor_data
        from sensor_msgs.msg import Imu
        from std_msgs.msg import Empty, String

        self._types = {"Twist": Twist, "String": String, "Empty": Empty,
                       "List": ListControllers, "Switch": SwitchController}
        topics, services = self.profile.topics, self.profile.services

        def build(node: Any) -> None:
            qos = reliable_qos(10)
            self._pubs = {
                "twist": node.create_publisher(Twist, self.profile.motion_topic, qos),
                "animation": node.create_publisher(String, topics.animation_select, qos),
                "estop": node.create_publisher(Empty, topics.emergency_stop, qos),
            }
            self._clients = {
                "list": node.create_client(ListControllers, services.list_controllers),
                "switch": node.create_client(SwitchController, services.switch_controller),
            }
            node.create_subscription(String, topics.active_source, self._on_active_source, qos)
            node.create_subscription(Empty, topics.emergency_stop, self._on_estop, qos)
            node.create_subscription(Imu, topics.imu, self._on_imu, qos_profile_sensor_data)
            node.create_timer(_TIMER_PERIOD_S, self._on_timer)

        try:
            self._ros.start(build, at_exit=self.close)
        except Exception as exc:
            self._pubs, self._clients = {}, {}
            raise BackendError(f"cannot create the Pupper v3 node: {exc}") from exc

    def wait_for_robot(self, timeout_s: float) -> None:
        """Block until controller_manager answers, an IMU message arrived and (mux layout) the mux
        listens; BackendError saying what is missing otherwise. Wall clock: discovery is real time."""
        wall = MonotonicClock()
        deadline = wall.now() + timeout_s
        domain = os.environ.get("ROS_DOMAIN_ID", "0")
        checks = [
            (lambda: self._clients["list"].service_is_ready() and self._clients["switch"].service_is_ready(),
             f"{self.profile.services.list_controllers} did not appear"),
            (lambda: self._imu_count > 0, f"no IMU message on {self.profile.topics.imu}"),
        ]
        if self.profile.layout == "mux":
            checks.append((lambda: self._pubs["twist"].get_subscription_count() > 0,
                           f"nothing (cmd_vel_mux) subscribes {self.profile.motion_topic}"))
        for ready, what in checks:
            while not ready():
                if wall.now() >= deadline:
                    raise BackendError(NOT_VISIBLE_MESSAGE.format(domain=domain, what=what, timeout=timeout_s))
                wall.sleep(0.02)

    def close(self) -> None:
        """Zero the motion (acknowledged, bounded), tear down; idempotent, also at exit."""
        if not self._ros.is_open:
            self._ros.release()  # an earlier close was interrupted after teardown
            return
        try:
            with self._lock:
                self._twist = None
                self._zero_until = None
                self._publish_zero_locked(repeats=3)
            from rclpy.duration import Duration

            pub = self._pubs.get("twist")
            if pub is not None and pub.get_subscription_count() > 0:
                pub.wait_for_all_acked(Duration(nanoseconds=int(0.5e9)))
        except Exception:
            log.exception("pupper-v3: could not send the final zero velocity")
        finally:
            self._teardown()
        self._ros.release()

    # -- commands (any thread, never blocking) ------------------------------------------------
    def move(self, *, linear_x_mps: float, angular_z_radps: float) -> None:
        """Publish this Twist now and re-publish it at publish_hz until :meth:`halt`."""
        with self._lock:
            self._twist = (float(linear_x_mps), float(angular_z_radps))
            self._zero_until = None
            self._publish_twist_locked(*self._twist)

    def halt(self) -> None:
        """Zero velocity now; zeros kept up for ZERO_HOLD_S (mux) or sent 3 times (no mux)."""
        if not self._ros.is_open:
            return
        with self._lock:
            self._twist = None
            if self.profile.layout == "mux":
                self._zero_until = self._clock.now() + ZERO_HOLD_S
                self._publish_twist_locked(0.0, 0.0)
            else:
                self._publish_zero_locked(repeats=3)

    def play_animation(self, name: str) -> None:
        msg = self._types["String"]()
        msg.data = name
        self._pubs["animation"].publish(msg)
        self.animations_published.append(name)

    def emergency_stop(self) -> None:
        self._pubs["estop"].publish(self._types["Empty"]())

    def list_controllers(self) -> Pending:
        request = self._types["List"].Request()
        return Pending(self._clients["list"].call_async(request), kind="list",
                       issued_at=self._clock.now(), convert=_controller_states)

    def switch_controllers(self, *, activate: list[str], deactivate: list[str], strict: bool) -> Pending:
        srv = self._types["Switch"]
        request = srv.Request()
        request.activate_controllers = list(activate)
        request.deactivate_controllers = list(deactivate)
        request.strictness = srv.Request.STRICT if strict else srv.Request.BEST_EFFORT
        request.activate_asap = True
        request.timeout.sec = int(self.profile.answer_timeout_s)
        return Pending(self._clients["switch"].call_async(request), kind="switch",
                       issued_at=self._clock.now(), convert=_switch_answer)

    def observe(self) -> Observation:
        def count(pub: Any) -> int:
            try:
                return pub.get_subscription_count()
            except Exception as exc:  # destroyed by a close in another thread
                log.debug("pupper-v3: cannot count subscribers: %s", exc)
                return 0

        with self._lock:
            return Observation(
                active_source=self._active_source, active_source_at=self._active_source_at,
                publishing_since=self._publishing_since, estops=self._estops,
                imu_at=self._imu_at, imu_count=self._imu_count,
                motion_listeners=count(self._pubs["twist"]) if self._pubs else 0,
                animation_listeners=count(self._pubs["animation"]) if self._pubs else 0)

    # -- node thread -------------------------------------------------------------------------
    def _on_active_source(self, msg: Any) -> None:
        with self._lock:
            self._active_source, self._active_source_at = str(msg.data), self._clock.now()

    def _on_estop(self, _msg: Any) -> None:
        with self._lock:
            self._estops += 1
        log.warning("pupper-v3: emergency stop seen on %s", self.profile.topics.emergency_stop)

    def _on_imu(self, _msg: Any) -> None:
        with self._lock:
            self._imu_at = self._clock.now()
            self._imu_count += 1

    def _on_timer(self) -> None:
        with self._lock:
            now = self._clock.now()
            if now - self._last_sent < 1.0 / self.profile.publish_hz - _TIMER_PERIOD_S / 2:
                return
            if self._twist is not None:
                self._publish_twist_locked(*self._twist)
            elif self._zero_until is not None and now < self._zero_until:
                self._publish_twist_locked(0.0, 0.0)
            elif self._zero_until is not None:
                self._zero_until = None
                self._publishing_since = None  # silent from here: the mux will drop our input

    # -- internals ---------------------------------------------------------------------------
    def _publish_twist_locked(self, linear_x_mps: float, angular_z_radps: float) -> None:
        msg = self._types["Twist"]()
        msg.linear.x = linear_x_mps
        msg.angular.z = angular_z_radps
        self._pubs["twist"].publish(msg)
        now = self._clock.now()
        self._last_sent = now
        if self._publishing_since is None:
            self._publishing_since = now
        self.twists_published += 1

    def _publish_zero_locked(self, *, repeats: int) -> None:
        for _ in range(repeats):
            self._publish_twist_locked(0.0, 0.0)
        if self.profile.layout != "mux":
            self._publishing_since = None

    def _teardown(self) -> None:
        try:
            self._ros.stop()
        finally:
            self._pubs, self._clients = {}, {}
