"""The ROS 2 bridge: the only code that publishes robot commands (the lab's ``ros2_pupper_bridge.py``).

:class:`PupperBridge` owns an rclpy node on a private context, its two publishers and an executor
thread. The caller (the tick loop, via :class:`~pupper_bt.backends.ros2.Ros2Backend`) never waits on
ROS: ``start_motion()`` publishes the first Twist at once and returns; a 100 Hz timer in the node
thread re-publishes it at ``republish_hz`` and ends the motion at its deadline to the nearest 10 ms
with zero velocity, so the motion lasts its duration however late the next tick comes, and if the
tick loop dies the robot still stops at the deadline.

Ordering matters: every publish of a motion, its end and any stop happens under one lock, so a
re-publish of an old motion can never land after the zero that ended it (both go out on one reliable
writer, and DDS keeps one writer's samples in order).
"""

from __future__ import annotations

import json
import logging
import threading
from dataclasses import dataclass
from typing import Any

from ..clock import Clock, MonotonicClock
from ..errors import BackendError
from .runtime import (
    CMD_VEL_TOPIC,
    HIGH_LEVEL_TOPIC,
    SIM_STATE_TOPIC,
    import_rclpy,
    normalise_namespace,
    reliable_qos,
    resolve_topic,
)
from .node_thread import NodeThread

__all__ = ["PupperBridge", "NO_LISTENER_MESSAGE"]

log = logging.getLogger("pupper_bt")

NO_LISTENER_MESSAGE = (
    "no simulator or robot is listening on {topic}: start `python -m pupper_bt.sim{namespace_hint}`"
    " (or check ROS_DOMAIN_ID and the robot's network)"
)

_TIMER_PERIOD_S = 0.01  # how precisely a motion's end is kept; the re-publish rate is separate


@dataclass
class _Motion:
    linear_x_mps: float
    angular_z_radps: float
    deadline_s: float
    last_sent_s: float


class PupperBridge:
    """Publishes Twist on ``cmd_vel`` and String on ``pupper/high_level_command``.

    Times (``deadline_s``) are on ``clock``, the backend's clock. Nothing happens until
    :meth:`open`; :meth:`close` is idempotent and also runs at interpreter exit, so a forgotten
    close still sends the zero velocity.
    """

    def __init__(
        self,
        *,
        clock: Clock,
        namespace: str = "",
        node_name: str = "pupper_bt_bridge",
        cmd_vel_topic: str = CMD_VEL_TOPIC,
        high_level_topic: str = HIGH_LEVEL_TOPIC,
        republish_hz: float = 20.0,
        zero_repeats: int = 3,
        ack_timeout_s: float = 0.5,
    ) -> None:
        if republish_hz < 10.0:
            raise BackendError(
                f"republish_hz={republish_hz} is too slow: the simulator treats a Twist older than "
                f"0.5 s as zero; use 10 Hz or more"
            )
        self._clock = clock
        self.namespace = normalise_namespace(namespace)
        self._cmd_vel_topic = cmd_vel_topic
        self._high_level_topic = high_level_topic
        self._republish_period_s = 1.0 / republish_hz
        self._zero_repeats = max(1, int(zero_repeats))
        self._ack_timeout_s = ack_timeout_s
        self._lock = threading.Lock()
        self._motion: _Motion | None = None
        self._ros = NodeThread(node_name=node_name, namespace=self.namespace, who="ros2 bridge")
        self._cmd_pub: Any = None
        self._hl_pub: Any = None
        self._twist_type: Any = None
        self._string_type: Any = None
        self.published_twists = 0
        self.published_high_level: list[str] = []
        # What the simulator last reported on pupper/sim_state (None with a real robot: it has
        # no such topic). Reports show it; sim_state_silence_s() tells a vanished simulator.
        self.sim_state: dict | None = None
        self.sim_state_count = 0
        self._sim_state_at: float | None = None
        self._sim_state_period_s = 0.1

    # -- lifecycle --------------------------------------------------------------------------
    @property
    def cmd_vel_topic(self) -> str:
        return resolve_topic(self.namespace, self._cmd_vel_topic)

    @property
    def high_level_topic(self) -> str:
        return resolve_topic(self.namespace, self._high_level_topic)

    @property
    def is_open(self) -> bool:
        return self._ros.is_open

    @property
    def alive(self) -> bool:
        """The node thread is still spinning (False after close or if rclpy died)."""
        return self._ros.alive

    def open(self) -> None:
        """Create the node, publishers and timer; start the executor thread. Idempotent."""
        if self._ros.is_open:
            return
        import_rclpy()
        from geometry_msgs.msg import Twist
        from std_msgs.msg import String

        self._twist_type, self._string_type = Twist, String

        def build(node: Any) -> None:
            qos = reliable_qos(10)
            self._cmd_pub = node.create_publisher(Twist, self._cmd_vel_topic, qos)
            self._hl_pub = node.create_publisher(String, self._high_level_topic, qos)
            node.create_timer(_TIMER_PERIOD_S, self._on_timer)
            node.create_subscription(String, SIM_STATE_TOPIC, self._on_sim_state, qos)

        try:
            self._ros.start(build, at_exit=self.close)
        except Exception as exc:
            self._cmd_pub = self._hl_pub = None
            raise BackendError(f"cannot create the ROS 2 bridge node: {exc}") from exc
        log.info("ros2 bridge: publishing %s and %s", self.cmd_vel_topic, self.high_level_topic)

    def wait_for_listener(self, timeout_s: float) -> None:
        """Block until something subscribes ``cmd_vel``, or raise BackendError after ``timeout_s``.

        Called once from ``connect()``, before any plan runs, so it may block. Wall-clock on
        purpose: discovery happens in real time whatever clock the plan runs on.
        """
        wall = MonotonicClock()
        deadline = wall.now() + timeout_s
        while self._cmd_pub.get_subscription_count() == 0:
            if wall.now() >= deadline:
                hint = f" --namespace {self.namespace.strip('/')}" if self.namespace else ""
                raise BackendError(
                    NO_LISTENER_MESSAGE.format(topic=self.cmd_vel_topic, namespace_hint=hint)
                )
            wall.sleep(0.02)
        # Our writer has matched the reader, but the reader may not have matched us yet; until
        # it has, samples wait for a retransmission. One zero Twist (harmless: no plan runs yet)
        # acknowledged end to end shows the path is open, so the first real command is not late.
        with self._lock:
            self._publish_twist_locked(0.0, 0.0)
        from rclpy.duration import Duration

        ack_wait_s = max(0.5, deadline - wall.now())
        if not self._cmd_pub.wait_for_all_acked(Duration(nanoseconds=int(ack_wait_s * 1e9))):
            # Not fatal: DDS will still deliver, a slow heartbeat only makes the first command late.
            log.warning("ros2 bridge: %s did not acknowledge within %.1f s; the first command may "
                        "arrive late", self.cmd_vel_topic, ack_wait_s)
        # The high-level topic is discovered alongside; give it what is left of the timeout.
        while self._hl_pub.get_subscription_count() == 0 and wall.now() < deadline:
            wall.sleep(0.02)
        # A simulator (a real robot has no pupper/sim_state) must have reported once before the
        # plan starts: only then can its silence tell that it vanished (sim_state_silence_s).
        sim_state_topic = resolve_topic(self.namespace, SIM_STATE_TOPIC)
        settle = max(deadline, wall.now() + 1.0)
        while self.sim_state_count == 0 and wall.now() < settle and (
                self._count_publishers(sim_state_topic) > 0):
            wall.sleep(0.02)
        if self._hl_pub.get_subscription_count() == 0:
            log.warning(
                "ros2 bridge: nothing subscribes %s: SIT/STAND/WAVE/STOP will not be heard "
                "(velocity commands will)", self.high_level_topic,
            )

    def _count_publishers(self, topic: str) -> int:
        try:
            return self._ros.node.count_publishers(topic)
        except Exception as exc:  # a node torn down meanwhile: nothing can be found on it
            log.debug("ros2 bridge: cannot count publishers of %s: %s", topic, exc)
            return 0

    def listener_count(self) -> int:
        """How many subscribers ``cmd_vel`` has now (0 when closed)."""
        if self._cmd_pub is None:
            return 0
        try:
            return self._cmd_pub.get_subscription_count()
        except Exception as exc:  # the publisher was destroyed by a close in another thread
            log.debug("ros2 bridge: cannot count subscribers of %s: %s", self.cmd_vel_topic, exc)
            return 0

    def close(self) -> None:
        """Zero the velocity, wait (bounded) until it is acknowledged, tear everything down.

        The atexit registration is dropped only once the teardown has finished: a close cut
        short (a KeyboardInterrupt inside it) runs again at exit. An rclpy context still alive
        when the interpreter exits aborts the process ("terminate called without an active
        exception", SIGABRT) as Fast DDS's threads are destroyed still running.
        """
        if not self._ros.is_open:
            self._ros.release()  # an earlier close was interrupted after teardown
            return
        try:
            with self._lock:
                self._motion = None
                self._publish_zero_locked()
            self._wait_acked()
        except Exception:
            log.exception("ros2 bridge: could not send the final zero velocity")
        finally:
            self._teardown()
        self._ros.release()

    # -- commands (any thread) ---------------------------------------------------------------
    def start_motion(self, *, linear_x_mps: float, angular_z_radps: float, deadline_s: float) -> None:
        """Publish the Twist now and keep it up until ``deadline_s``, then zero it."""
        self._require_open()
        with self._lock:
            self._motion = _Motion(linear_x_mps, angular_z_radps, deadline_s, self._clock.now())
            self._publish_twist_locked(linear_x_mps, angular_z_radps)

    def end_motion(self) -> bool:
        """End the running motion with zero velocity; False if the timer had already ended it."""
        if not self._ros.is_open:
            return False
        with self._lock:
            if self._motion is None:
                return False
            self._motion = None
            self._publish_zero_locked()
            return True

    def stop(self) -> None:
        """Zero velocity (several times) and STOP on the high-level topic."""
        if not self._ros.is_open:
            return
        with self._lock:
            self._motion = None
            self._publish_zero_locked()
            self._publish_string_locked("STOP")

    def send_high_level(self, command: str) -> None:
        self._require_open()
        with self._lock:
            self._publish_string_locked(command)

    # -- node thread -------------------------------------------------------------------------
    def _on_sim_state(self, msg: Any) -> None:
        try:
            state = json.loads(msg.data)
        except ValueError:
            return
        if isinstance(state, dict):
            now = self._clock.now()
            if self._sim_state_at is not None:  # smoothed, to know what "late" means at any --rate
                self._sim_state_period_s += 0.2 * ((now - self._sim_state_at) - self._sim_state_period_s)
            self.sim_state = state
            self.sim_state_count += 1
            self._sim_state_at = now

    def sim_state_silence_s(self, *, minimum_s: float = 1.5, periods: float = 5.0) -> float | None:
        """How long the simulator has been silent on ``pupper/sim_state`` if that is longer than
        ``minimum_s`` and ``periods`` of its own publish period, else None. None too when no
        simulator ever reported (a real robot has no such topic)."""
        if self._sim_state_at is None:
            return None
        silence = self._clock.now() - self._sim_state_at
        return silence if silence > max(minimum_s, periods * self._sim_state_period_s) else None

    def _on_timer(self) -> None:
        with self._lock:
            motion = self._motion
            if motion is None:
                return
            now = self._clock.now()
            if now >= motion.deadline_s:
                self._motion = None
                self._publish_zero_locked()
            # Half a timer period early, so the re-publish rate is the one asked for, not less.
            elif now - motion.last_sent_s >= self._republish_period_s - _TIMER_PERIOD_S / 2:
                motion.last_sent_s = now
                self._publish_twist_locked(motion.linear_x_mps, motion.angular_z_radps)

    # -- internals ---------------------------------------------------------------------------
    def _require_open(self) -> None:
        if not self._ros.is_open:
            raise BackendError("the ROS 2 bridge is not connected: call connect() first")

    def _publish_twist_locked(self, linear_x_mps: float, angular_z_radps: float) -> None:
        msg = self._twist_type()
        msg.linear.x = float(linear_x_mps)
        msg.angular.z = float(angular_z_radps)
        self._cmd_pub.publish(msg)
        self.published_twists += 1

    def _publish_zero_locked(self) -> None:
        # Reliable QoS already retransmits; the repeats cover a robot that subscribes best-effort.
        for _ in range(self._zero_repeats):
            self._publish_twist_locked(0.0, 0.0)

    def _publish_string_locked(self, data: str) -> None:
        msg = self._string_type()
        msg.data = data
        self._hl_pub.publish(msg)
        self.published_high_level.append(data)

    def _wait_acked(self) -> None:
        from rclpy.duration import Duration

        timeout = Duration(nanoseconds=int(self._ack_timeout_s * 1e9))
        for pub in (self._cmd_pub, self._hl_pub):
            if pub is not None and pub.get_subscription_count() > 0:
                if not pub.wait_for_all_acked(timeout):
                    log.warning("ros2 bridge: %s not acknowledged within %.1f s",
                                pub.topic_name, self._ack_timeout_s)

    def _teardown(self) -> None:
        try:
            self._ros.stop()
        finally:
            self._cmd_pub = self._hl_pub = None
