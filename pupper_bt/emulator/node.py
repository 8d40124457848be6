"""The emulated robot on rclpy: the stock Pupper v3's topics and services, one process.

Nodes (named as on the robot): ``cmd_vel_mux`` (mux layout only: the inputs in, ``/cmd_vel`` and
``/cmd_vel_mux/active_source`` out, every 50 ms), ``controller_manager`` (``switch_controller``,
``list_controllers``, and the broadcasters: ``/imu_sensor_broadcaster/imu`` sensor_msgs/Imu,
``/joint_states`` and ``/joint_states_throttled`` sensor_msgs/JointState), ``neural_controller``
(``/cmd_vel``, ``/emergency_stop``), ``animation_controller_py`` (``~/animation_select``),
``joy_util_node`` (``/joy`` buttons: e-stop 12, release 9; it publishes ``/emergency_stop``), and
``pupper_emulator``, which publishes ``/pupper_emulator/state`` (std_msgs/String, one JSON object,
see :meth:`EmulatedRobot.state`) at ``state_hz`` and after every event. All callbacks run in one
executor thread, so the model needs no lock.
"""

from __future__ import annotations

import json
import math
from typing import Any, Callable

from ..clock import Clock
from ..ros2.interfaces import controller_manager_msg, controller_manager_srv
from ..ros2.runtime import reliable_qos
from .mux import Velocity
from .robot import EmulatedRobot

__all__ = ["EmulatorNodes", "pose_line"]


def pose_line(state: dict) -> str:
    return (f"pose x={state['x_m']:.2f}, y={state['y_m']:.2f}, theta={state['theta_rad']:.2f}, "
            f"legs={state['legs']}")


def _velocity(msg: Any) -> Velocity:
    return Velocity(float(msg.linear.x), float(msg.linear.y), float(msg.angular.z))


class EmulatorNodes:
    """Owns the emulator's rclpy nodes; construction does nothing, :meth:`open` creates them."""

    def __init__(self, *, robot: EmulatedRobot, clock: Clock,
                 echo: Callable[[str], None] | None = print, pose_every_s: float = 1.0) -> None:
        self.robot = robot
        self.profile = robot.profile
        self._clock = clock
        self._echo = echo
        self.pose_every_s = pose_every_s
        self._nodes: list[Any] = []
        self._msgs: dict[str, Any] = {}
        self._pubs: dict[str, Any] = {}
        self._printed: tuple[str, str] | None = None
        self._printed_s = -math.inf
        self._throttle_s = -math.inf
        self.published = {"imu": 0, "joint_states": 0, "cmd_vel": 0}

    # -- lifecycle --------------------------------------------------------------------------
    def open(self, context: Any) -> list[Any]:
        """Create the nodes on ``context``; returns them for an executor."""
        from geometry_msgs.msg import Twist
        from rclpy.node import Node
        from sensor_msgs.msg import Imu, JointState, Joy
        from std_msgs.msg import Empty, String

        srv, msg = controller_manager_srv(), controller_manager_msg()
        self._msgs = {"Twist": Twist, "String": String, "Empty": Empty, "Imu": Imu,
                      "JointState": JointState, "ControllerState": msg.ControllerState}
        topics, qos, p = self.profile.topics, reliable_qos(10), self.profile

        def node(name: str) -> Any:
            made = Node(name, context=context)
            self._nodes.append(made)
            return made

        if self.robot.mux is not None:
            mux = node("cmd_vel_mux")
            for topic in self.robot.mux.topics:
                mux.create_subscription(
                    Twist, topic, lambda m, t=topic: self._on_mux_input(t, m), qos)
            self._pubs["cmd_vel"] = mux.create_publisher(Twist, topics["cmd_vel"], qos)
            self._pubs["active_source"] = mux.create_publisher(
                String, topics["active_source"], qos)
            mux.create_timer(p.mux_period_s, self._on_mux_timer)
        cm = node("controller_manager")
        cm.create_service(srv.SwitchController, self.profile.services["switch_controller"],
                          self._on_switch)
        cm.create_service(srv.ListControllers, self.profile.services["list_controllers"],
                          self._on_list)
        self._pubs["imu"] = cm.create_publisher(Imu, topics["imu"], qos)
        self._pubs["joint_states"] = cm.create_publisher(JointState, topics["joint_states"], qos)
        self._pubs["joint_states_throttled"] = cm.create_publisher(
            JointState, topics["joint_states_throttled"], qos)
        cm.create_timer(1.0 / p.control_hz, self._on_control)
        cm.create_timer(1.0 / p.imu_hz, self._on_imu)
        cm.create_timer(1.0 / p.joint_states_hz, self._on_joint_states)
        neural = node("neural_controller")
        neural.create_subscription(Twist, topics["cmd_vel"], self._on_cmd_vel, qos)
        neural.create_subscription(Empty, topics["emergency_stop"], self._on_estop, qos)
        anim = node("animation_controller_py")
        anim.create_subscription(String, topics["animation_select"], self._on_animation, qos)
        joy = node("joy_util_node")
        joy.create_subscription(Joy, topics["joy"], self._on_joy, qos)
        self._pubs["emergency_stop"] = joy.create_publisher(Empty, topics["emergency_stop"], qos)
        self._joy_node = joy
        emulator = node("pupper_emulator")
        self._pubs["state"] = emulator.create_publisher(String, topics["emulator_state"], qos)
        emulator.create_timer(1.0 / p.state_hz, self._publish_state)
        return list(self._nodes)

    def close(self) -> None:
        """Destroy the nodes (idempotent)."""
        while self._nodes:
            self._nodes.pop().destroy_node()

    @property
    def started_message(self) -> str:
        topics = self.profile.topics
        inputs = (" > ".join(self.robot.mux.topics) + f" -> {topics['cmd_vel']}"
                  if self.robot.mux is not None else f"teleop publishes {topics['cmd_vel']}")
        walking = self.profile.joystick_controllers[0]
        start = "active" if self.robot.cm.is_active(walking) else "inactive"
        return (f"Pupper v3 emulator started (layout={self.robot.layout}: {inputs}; "
                f"{walking} {start}).\n"
                f"Services {self.profile.services['switch_controller']}, "
                f"{self.profile.services['list_controllers']}; animations on "
                f"{topics['animation_select']}: {', '.join(sorted(self.robot.player.animations))}; "
                f"state on {topics['emulator_state']}.")

    def start(self) -> None:
        """The start-up lines and the first state at once, not one period later."""
        self._emit(self.robot.startup_events)

    # -- callbacks --------------------------------------------------------------------------
    def _now(self) -> float:
        return self._clock.now()

    def _on_mux_input(self, topic: str, msg: Any) -> None:
        self._emit(self.robot.mux_input(topic=topic, velocity=_velocity(msg), now_s=self._now()))

    def _on_mux_timer(self) -> None:
        publish, events = self.robot.mux_tick(now_s=self._now())
        if publish is not None:
            twist = self._msgs["Twist"]()
            twist.linear.x, twist.linear.y = publish.linear_x_mps, publish.linear_y_mps
            twist.angular.z = publish.angular_z_radps
            self._pubs["cmd_vel"].publish(twist)
            self.published["cmd_vel"] += 1
        if events:
            source = self._msgs["String"]()
            source.data = self.robot.mux.active_source
            self._pubs["active_source"].publish(source)
        self._emit(events)

    def _on_cmd_vel(self, msg: Any) -> None:
        self._emit(self.robot.cmd_vel(velocity=_velocity(msg), now_s=self._now()), state=False)

    def _on_estop(self, msg: Any) -> None:
        self._emit(self.robot.emergency_stop(now_s=self._now()))

    def _on_animation(self, msg: Any) -> None:
        self._emit(self.robot.select_animation(name=str(msg.data), now_s=self._now()))

    def _on_joy(self, msg: Any) -> None:
        now = self._now()
        for action in self.robot.joy(buttons=list(msg.buttons), now_s=now):
            if action[0] == "estop":
                self._pubs["emergency_stop"].publish(self._msgs["Empty"]())
                self._emit(["[joy_util_node] e-stop button: published /emergency_stop"])
            else:
                _, events = self.robot.switch(activate=action[1], deactivate=action[2],
                                              strictness=1, now_s=now, caller="joy_util_node")
                self._emit(events)

    def _on_switch(self, request: Any, response: Any) -> Any:
        result, events = self.robot.switch(
            activate=list(request.activate_controllers),
            deactivate=list(request.deactivate_controllers),
            strictness=int(request.strictness), now_s=self._now())
        response.ok, response.message = result.ok, result.message
        self._emit(events)
        return response

    def _on_list(self, request: Any, response: Any) -> Any:
        infos, events = self.robot.list_controllers(now_s=self._now())
        state_type = self._msgs["ControllerState"]
        response.controller = [state_type(
            name=i.name, state=i.state, type=i.type, is_async=False,
            update_rate=i.update_rate_hz, claimed_interfaces=list(i.claimed_interfaces),
            required_command_interfaces=list(i.required_command_interfaces),
            required_state_interfaces=list(i.required_state_interfaces)) for i in infos]
        self._emit(events)
        return response

    def _on_control(self) -> None:
        now = self._now()
        self._emit(self.robot.step(now_s=now))
        state = self.robot.state(now)
        key = (pose_line(state), state["legs"])
        moving = any(state[k] != 0.0 for k in ("linear_x_mps", "linear_y_mps", "angular_z_radps"))
        if self._printed is None or (key != self._printed and (
                key[1] != self._printed[1] or not moving
                or now - self._printed_s >= self.pose_every_s)):
            self._say(key[0])
            self._printed, self._printed_s = key, now

    def _on_imu(self) -> None:
        if not self.robot.cm.is_active("imu_sensor_broadcaster"):
            return
        imu = self._msgs["Imu"]()
        imu.header.stamp = self._joy_node.get_clock().now().to_msg()
        imu.header.frame_id = self.profile.imu_frame_id
        half = 0.5 * self.robot.theta_rad
        imu.orientation.z, imu.orientation.w = math.sin(half), math.cos(half)
        imu.angular_velocity.z = self.robot.velocity.angular_z_radps
        imu.linear_acceleration.z = 9.81
        self._pubs["imu"].publish(imu)
        self.published["imu"] += 1

    def _on_joint_states(self) -> None:
        if not self.robot.cm.is_active("joint_state_broadcaster"):
            return
        joints = self._msgs["JointState"]()
        joints.header.stamp = self._joy_node.get_clock().now().to_msg()
        joints.name = list(self.profile.joints)
        joints.position = [float(v) for v in self.robot.joint_positions()]
        joints.velocity = [0.0] * len(self.profile.joints)
        self._pubs["joint_states"].publish(joints)
        self.published["joint_states"] += 1
        now = self._now()
        if now - self._throttle_s >= 1.0 / self.profile.joint_states_throttled_hz:
            self._throttle_s = now
            self._pubs["joint_states_throttled"].publish(joints)

    # -- output -----------------------------------------------------------------------------
    def _emit(self, lines: list[str], *, state: bool = True) -> None:
        for line in lines:
            self._say(line)
        self.robot.counts["events"] += len(lines)
        if lines and state:
            self._publish_state()

    def _publish_state(self) -> None:
        if "state" not in self._pubs:
            return
        data = self.robot.state(self._now())
        data["published"] = dict(self.published)
        msg = self._msgs["String"]()
        msg.data = json.dumps(data, separators=(",", ":"))
        self._pubs["state"].publish(msg)

    def _say(self, line: str) -> None:
        if self._echo is not None:
            self._echo(line)
