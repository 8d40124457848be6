"""A robot link on the fake clock for the Pupper v3 backend's unit tests.

It models only what the backend reads back, as the robot's software does it (DESIGN 3.7): the
controller manager's strict/best-effort switch, the mux's winner, the animation node switching to
its forward controllers, /emergency_stop, the IMU. Across processes the backend is tested against
the real-rclpy emulator instead (tests/test_pupper_v3.py).
"""

from __future__ import annotations

from dataclasses import dataclass

from pupper_bt.ros2.robot_link import Observation


@dataclass
class FakePending:
    answer: object
    issued_at: float
    kind: str
    ready_at: float
    clock: object
    error: str | None = None

    def done(self) -> bool:
        return self.clock.now() >= self.ready_at

    def result(self):
        return self.answer


class FakeLink:
    """The robot as the backend sees it. ``log`` lists what reached it, in order."""

    def __init__(self, *, clock, profile, answer_delay_s: float = 0.0) -> None:
        self.clock = clock
        self.profile = profile
        self.answer_delay_s = answer_delay_s
        self.is_open = False
        self.alive = True
        self.states = {name: "inactive" for name in (
            profile.walking_controller, *profile.deactivate_on_stand)}
        self.log: list[tuple] = []
        self.estops = 0
        self.teleop = False          # the joystick is being used
        self.mux_running = True
        self.imu_stopped_at: float | None = None
        self.animation_node = True
        self.switch_ok = True
        self._twist = None
        self._source: tuple[str, float] | None = None
        self._since: float | None = None

    # lifecycle
    def open(self) -> None:
        self.is_open = True

    def wait_for_robot(self, timeout_s: float) -> None:
        pass

    def close(self) -> None:
        self.is_open = False

    # commands
    def move(self, *, linear_x_mps: float, angular_z_radps: float) -> None:
        now = self.clock.now()
        self.log.append(("twist", now, linear_x_mps, angular_z_radps))
        if self._since is None:
            self._since = now
        winner = "/teleop_cmd_vel" if self.teleop else self.profile.topics.mux_input
        if self.mux_running and (self._source is None or self._source[0] != winner):
            self._source = (winner, now)  # the mux reports its winner only when it changes

    def halt(self) -> None:
        self.log.append(("twist", self.clock.now(), 0.0, 0.0))

    def play_animation(self, name: str) -> None:
        self.log.append(("animation", self.clock.now(), name))
        if self.animation_node:  # it switches best-effort to the forward controllers itself
            self.states[self.profile.walking_controller] = "inactive"
            for c in self.profile.animation_controllers:
                self.states[c] = "active"

    def emergency_stop(self) -> None:
        self.press_estop()

    def list_controllers(self) -> FakePending:
        now = self.clock.now()
        self.log.append(("list", now))
        return FakePending(dict(self.states), now, "list", now + self.answer_delay_s, self.clock)

    def switch_controllers(self, *, activate, deactivate, strict) -> FakePending:
        now = self.clock.now()
        self.log.append(("switch", now, tuple(activate), tuple(deactivate), strict))
        ok = self.switch_ok and not (strict and (
            any(self.states.get(c) == "active" for c in activate)
            or any(self.states.get(c) != "active" for c in deactivate)))
        if ok:
            for c in deactivate:
                self.states[c] = "inactive"
            for c in activate:
                self.states[c] = "active"
        return FakePending((ok, "" if ok else "strict switch refused"), now, "switch",
                           now + self.answer_delay_s, self.clock)

    def observe(self) -> Observation:
        now = self.clock.now()
        imu_at = now if self.imu_stopped_at is None else self.imu_stopped_at
        return Observation(
            active_source=self._source[0] if self._source else None,
            active_source_at=self._source[1] if self._source else None,
            publishing_since=self._since, estops=self.estops, imu_at=imu_at, imu_count=1,
            motion_listeners=1 if self.mux_running else 0,
            animation_listeners=1 if self.animation_node else 0)

    # what a test does to the robot
    def press_estop(self) -> None:
        self.estops += 1
        self.log.append(("estop", self.clock.now()))
        for c in (self.profile.walking_controller, "neural_controller_three_legged"):
            self.states[c] = "inactive"

    def take_joystick(self) -> None:
        self.teleop = True
        self._source = ("/teleop_cmd_vel", self.clock.now())

    def first(self, kind: str) -> int:
        return next(i for i, entry in enumerate(self.log) if entry[0] == kind and (
            kind != "twist" or entry[2] or entry[3]))
