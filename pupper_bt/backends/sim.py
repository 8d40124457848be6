"""The in-process simulator backend (``--backend sim``): the shared kinematic model, no ROS.

It runs :class:`~pupper_bt.kinematics.KinematicModel` on the injected clock, exactly as the ROS 2
simulator node does, so a plan can be checked on any machine (and on a fake clock in tests) and
the final pose compared with what the ROS simulator reports.
"""

from __future__ import annotations

from typing import Callable

from ..clock import Clock
from ..commands import Command, CommandConfig, CommandSpec
from ..kinematics import IGNORED_MESSAGE, STALE_AFTER_S, KinematicModel, Pose, Segment, motion_names, postures
from .base import ActionState, BaseBackend, Progress

__all__ = ["SimBackend"]


class SimBackend(BaseBackend):
    """Drives a :class:`KinematicModel` the way the ROS bridge drives the simulator node.

    While a motion runs, every ``poll()`` re-sends its velocity (the bridge re-publishes its Twist;
    without that the model's staleness rule would stop the robot after ``stale_after_s``). The
    motion ends at exactly ``started + duration_s`` on the clock, however late the tick that sees
    it, so the pose does not depend on the tick rate.

    ``echo`` (default None: silent) receives the lab simulator's line,
    ``pose x=0.20, y=0.00, theta=0.00, state=STAND``, whenever a command has changed the pose or
    state: at the end of a motion, at a posture command, at a stop; and
    ``ignored: sitting (MOVE_FORWARD); the robot moves only after STAND`` for a motion sent to a
    sitting robot (see :mod:`pupper_bt.kinematics`). The model's postures are the config's
    high-level commands (a config-added LIE_DOWN included) and its segments carry the config's
    command names; a high-level command the model cannot follow is FAILURE, never SUCCESS.
    """

    name = "sim"

    def __init__(
        self,
        *,
        clock: Clock,
        config: CommandConfig | None = None,
        stale_after_s: float = STALE_AFTER_S,
        echo: Callable[[str], None] | None = None,
    ) -> None:
        super().__init__(clock=clock, config=config)
        self._stale_after_s = stale_after_s
        self._echo = echo
        self._model: KinematicModel | None = None  # built on first use: constructors do nothing
        self._ignored: str | None = None  # a high-level name the model refused: FAILURE, not SUCCESS

    @property
    def model(self) -> KinematicModel:
        if self._model is None:
            self._model = KinematicModel(
                start_s=self._clock.now(), stale_after_s=self._stale_after_s,
                postures=postures(self.config), motion_names=motion_names(self.config))
        return self._model

    @property
    def pose(self) -> Pose:
        """The simulated robot now."""
        return self.model.pose(self._clock.now())

    def segments(self, *, after: int = 0) -> list[Segment]:
        """Each command as the model saw it (see :class:`~pupper_bt.kinematics.Segment`)."""
        return self.model.segments(after=after, now_s=self._clock.now())

    def describe(self) -> dict:
        """``{"pose": {...}, "sim": {counts, segments}}``: the final pose, what the model
        received, and each command's displacement, as plain data for the CLI's report."""
        return {"pose": self.pose.to_dict(),
                "sim": {**self.model.counts(),
                        "segments": [s.to_dict() for s in self.model.segments()]}}

    # -- contract ---------------------------------------------------------------------------
    def poll(self, command: Command) -> Progress:
        active = self._active
        if self._ignored is not None and active is not None and active.command == command:
            return Progress(ActionState.FAILED, self._ignored)
        if active is not None and active.command == command and not active.done:
            if active.spec.kind == "motion":
                now = self._clock.now()
                if now < active.started_at + active.spec.duration_s:
                    self._velocity(active.spec, now)
        return super().poll(command)

    # -- hooks ------------------------------------------------------------------------------
    def _velocity(self, spec: CommandSpec, now_s: float) -> None:
        self.model.command_velocity(
            linear_x_mps=spec.linear_x_mps, angular_z_radps=spec.angular_z_radps, now_s=now_s
        )

    def _send_start(self, command: Command, spec: CommandSpec) -> None:
        now = self._clock.now()
        self._ignored = None
        if spec.kind == "motion":
            self._velocity(spec, now)
            last = self.model.last_segment()
            if last is not None and last.kind == "ignored" and self._echo is not None:
                self._echo(IGNORED_MESSAGE.format(reason=last.reason, label=last.label))
        elif spec.high_level:
            if not self.model.high_level(spec.high_level, now_s=now):
                self._ignored = (f"the simulator has no {spec.high_level}: it knows only "
                                 f"{', '.join(self.model.known)}")
            self._say(now)

    def _send_end(self, command: Command, spec: CommandSpec) -> None:
        active = self._active
        end_s = self._clock.now()
        if active is not None:
            end_s = min(end_s, active.started_at + spec.duration_s)
        self.model.command_velocity(linear_x_mps=0.0, angular_z_radps=0.0, now_s=end_s)
        self._say(end_s)

    def _send_stop(self) -> None:
        now = self._clock.now()
        self.model.command_velocity(linear_x_mps=0.0, angular_z_radps=0.0, now_s=now)
        self.model.high_level("STOP", now_s=now)
        self._say(now)

    def _say(self, now_s: float) -> None:
        if self._echo is not None:
            self._echo(self.model.pose(now_s).line)
