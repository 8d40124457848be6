"""neural_controller's behaviour as seen from outside (ros2_ws/src/neural_controller).

* ``on_activate`` forgets every Twist received before it (the command buffer is cleared, the
  command set to zero) and clears an e-stop; for ``init_duration_s`` the legs move to the default
  pose and no command is read; then the policy fades in over ``fade_in_duration_s`` (its actions
  are multiplied by 0 -> 1, which the emulator applies to the velocity it walks at).
* ``/cmd_vel`` is read every policy step and the last value is **held with no timeout**.
* ``/emergency_stop`` sets a latch that zeroes the commands and damps the joints (``estop_kd``)
  until the controller is activated again. The latch only matters while the controller runs
  (it is not consulted during the first ``init_duration_s``).
* Deactivation zeroes the commands and damps the joints.
"""

from __future__ import annotations

from .mux import ZERO, Velocity

__all__ = ["NeuralController", "PHASES"]

# What the legs are doing under this controller.
PHASES = ("inactive", "init", "fade_in", "walking", "estop")


class NeuralController:
    def __init__(self, *, name: str, init_duration_s: float, fade_in_duration_s: float) -> None:
        self.name = name
        self.init_duration_s = init_duration_s
        self.fade_in_duration_s = fade_in_duration_s
        self.active = False
        self.activated_s: float | None = None
        self.estop = False
        self._buffer: Velocity | None = None  # what /cmd_vel last delivered since activation
        self.command = ZERO  # what the policy is walking at (held)
        self.twists_ignored = 0  # arrived while inactive (cleared by the next activation)

    def on_activate(self, *, now_s: float) -> None:
        self.active = True
        self.activated_s = now_s
        self.estop = False
        self._buffer = None
        self.command = ZERO

    def on_deactivate(self) -> None:
        self.active = False
        self._buffer = None
        self.command = ZERO

    def on_twist(self, velocity: Velocity) -> None:
        if not self.active:
            self.twists_ignored += 1
            return
        self._buffer = velocity

    def on_emergency_stop(self) -> bool:
        """Latch the e-stop; returns whether it changes anything (the controller runs)."""
        if not self.active:
            return False
        self.estop = True
        return True

    def phase(self, now_s: float) -> str:
        if not self.active or self.activated_s is None:
            return "inactive"
        since = now_s - self.activated_s
        if since < self.init_duration_s:
            return "init"
        if self.estop:
            return "estop"
        if since < self.init_duration_s + self.fade_in_duration_s:
            return "fade_in"
        return "walking"

    def fade(self, now_s: float) -> float:
        """The policy's fade-in multiplier (0 before and during init, 1 once faded in)."""
        if self.phase(now_s) in ("inactive", "init", "estop"):
            return 0.0
        since = now_s - self.activated_s - self.init_duration_s
        return min(since / self.fade_in_duration_s, 1.0) if self.fade_in_duration_s > 0 else 1.0

    def step(self, now_s: float) -> Velocity:
        """One policy step: read the held command and return the velocity the body moves at."""
        phase = self.phase(now_s)
        if phase in ("inactive", "init"):
            return ZERO
        if self._buffer is not None:
            self.command = self._buffer
        if phase == "estop":
            return ZERO
        return self.command.scaled(self.fade(now_s))
