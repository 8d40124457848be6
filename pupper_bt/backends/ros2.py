"""The ROS 2 backend (``--backend ros2``): the lab's ``KarelPupper(mode="sim")``, the ROS 2 simulator.

Each command becomes the lab's mapping (DESIGN 3.3): a motion is a Twist on ``/cmd_vel`` kept up for
its ``duration_s`` and then zeroed; SIT/STAND/WAVE are Strings on ``/pupper/high_level_command``;
STOP is zero velocity plus ``STOP``. It drives the simulator (``python -m pupper_bt.sim``), or anything
that speaks its topics; ``namespace`` picks one of several. A real Pupper v3 has none of these
topics: it is ``--backend pupper-v3`` (:mod:`.pupper_v3`).

SUCCESS means observed: a command is done only when the simulator's state report
(``pupper/sim_state``) shows it arrived: its count went up (a high-level name the simulator does
not know, or no report at all, is FAILURE with the reason, never SUCCESS).

rclpy is imported in :meth:`connect`, never at import time, and behaviours never see it. Nothing
here blocks a tick: publishing is immediate and the re-publishing runs in the bridge's node thread.
"""

from __future__ import annotations

import logging
from typing import Any

from ..clock import Clock
from ..commands import Command, CommandConfig, CommandSpec
from ..errors import BackendError
from ..hints import flag_hint
from ..kinematics import IGNORED_MESSAGE
from ..ros2.bridge import PupperBridge
from ..ros2.runtime import CMD_VEL_TOPIC, HIGH_LEVEL_TOPIC, normalise_namespace
from .base import ActionState, BaseBackend, Progress

__all__ = ["Ros2Backend", "DEFAULT_SUBSCRIBER_TIMEOUT_S"]

log = logging.getLogger("pupper_bt")

DEFAULT_SUBSCRIBER_TIMEOUT_S = 5.0


class Ros2Backend(BaseBackend):
    """Publishes validated commands to a ROS 2 robot or simulator.

    ``connect()`` starts the node and waits up to ``subscriber_timeout_s`` for a ``/cmd_vel``
    subscriber (BackendError naming the fix if none). ``close()`` zeroes the velocity, waits until
    the robot has acknowledged it, and shuts rclpy down. Ctrl+C keeps working because rclpy runs
    without its own signal handlers (see :mod:`pupper_bt.ros2.runtime`).
    """

    name = "ros2"

    def __init__(
        self,
        *,
        clock: Clock,
        config: CommandConfig | None = None,
        namespace: str = "",
        subscriber_timeout_s: float = DEFAULT_SUBSCRIBER_TIMEOUT_S,
        cmd_vel_topic: str = CMD_VEL_TOPIC,
        high_level_topic: str = HIGH_LEVEL_TOPIC,
        republish_hz: float = 20.0,
        zero_repeats: int = 3,
        node_name: str = "pupper_bt_bridge",
    ) -> None:
        super().__init__(clock=clock, config=config)
        self._baseline: dict | None = None  # the simulator's counts when the command started
        if subscriber_timeout_s <= 0:
            raise BackendError("subscriber_timeout_s must be positive")
        self.namespace = normalise_namespace(namespace)
        self.subscriber_timeout_s = subscriber_timeout_s
        self._bridge = PupperBridge(
            clock=clock,
            namespace=self.namespace,
            node_name=node_name,
            cmd_vel_topic=cmd_vel_topic,
            high_level_topic=high_level_topic,
            republish_hz=republish_hz,
            zero_repeats=zero_repeats,
        )

    @property
    def bridge(self) -> PupperBridge:
        return self._bridge

    def describe(self) -> dict[str, Any]:
        """``{"ros2": {...}}``: where the commands went and how many, merged into the CLI's report.
        ``sim_state`` is the simulator's last report (pose, state), or None on a real robot."""
        return {"ros2": {
            "cmd_vel_topic": self._bridge.cmd_vel_topic,
            "high_level_topic": self._bridge.high_level_topic,
            "twists_published": self._bridge.published_twists,
            "high_level_published": list(self._bridge.published_high_level),
            "sim_state": self._bridge.sim_state,
        }}

    # -- contract ---------------------------------------------------------------------------
    def connect(self) -> None:
        """Start the bridge and make sure something listens on ``/cmd_vel``. Idempotent."""
        if self._bridge.is_open:
            return
        try:
            self._bridge.open()
            self._bridge.wait_for_listener(self.subscriber_timeout_s)
        except BaseException:  # a timeout or Ctrl+C while waiting: leave no node behind
            self._bridge.close()
            raise
        log.info("ros2: connected, %d subscriber(s) on %s",
                 self._bridge.listener_count(), self._bridge.cmd_vel_topic)

    def poll(self, command: Command) -> Progress:
        if self._active is not None and not self._bridge.alive:
            return Progress(ActionState.FAILED, "the ROS 2 bridge stopped: restart the command")
        active = self._active
        # Also while a finished command waits for the simulator's report that confirms it.
        if active is not None and active.command == command and active.spec.kind != "stop":
            # A robot that vanished mid-command has not done it: FAILURE, never SUCCESS. A clean
            # exit drops the subscriber at once; a killed simulator only falls silent (DDS keeps
            # its subscription until the lease expires, 20 s by default).
            if self._bridge.listener_count() == 0:
                return Progress(
                    ActionState.FAILED,
                    f"nothing listens on {self._bridge.cmd_vel_topic} any more: is the simulator "
                    f"or robot still running?",
                )
            silence = self._bridge.sim_state_silence_s()
            if silence is not None:
                return Progress(
                    ActionState.FAILED,
                    f"the simulator stopped reporting (no pupper/sim_state for {silence:.1f} s): "
                    f"is `python -m pupper_bt.sim` still running?",
                )
        progress = super().poll(command)
        if progress.state is ActionState.DONE and active is not None and active.spec.kind != "stop":
            return self._observed(active.command, active.spec)
        return progress

    def _observed(self, command: Command, spec: CommandSpec) -> Progress:
        """DONE once the simulator's report shows the command arrived, FAILED if it shows it was
        refused or nothing reports; RUNNING while the next report is due (its timeout bounds it)."""
        state = self._bridge.sim_state
        if state is None:
            return Progress(ActionState.FAILED, (
                f"no simulator state on pupper/sim_state: nothing confirms {command} happened "
                "(start `python -m pupper_bt.sim`"
                + flag_hint("--backend", "; a real Pupper v3 is --backend pupper-v3", "") + ")"))
        before = self._baseline or {}
        if spec.kind == "high_level":
            if state.get("unknown_high_level", 0) > before.get("unknown_high_level", 0):
                return Progress(ActionState.FAILED, (
                    f"the simulator ignored {spec.high_level}: it does not model it (start "
                    "`python -m pupper_bt.sim --config FILE` with the commands config that adds it)"))
            name = spec.high_level or command.value
            counts, earlier = state.get("high_level_counts") or {}, before.get("high_level_counts") or {}
            arrived = counts.get(name, 0) > earlier.get(name, 0)
        else:
            arrived = state.get("velocity_commands", 0) > before.get("velocity_commands", 0)
        return Progress(ActionState.DONE) if arrived else Progress(ActionState.RUNNING)

    def close(self) -> None:
        self._bridge.close()

    # -- hooks ------------------------------------------------------------------------------
    def _send_start(self, command: Command, spec: CommandSpec) -> None:
        state = self._bridge.sim_state
        self._baseline = dict(state) if state is not None else None
        if not self._bridge.is_open:
            raise BackendError(
                "the ros2 backend is not connected: call connect() first (or use `with backend:`)"
            )
        if spec.kind == "motion":
            state = self._bridge.sim_state
            if state is not None and state.get("blocked"):  # a posture that ignores velocity
                # The simulator says so in its own terminal; this says it where the person is
                # looking (the program that sent it), as the in-process simulator's echo does.
                log.warning("%s", IGNORED_MESSAGE.format(reason=state["blocked"], label=command.value))
            started = self._active.started_at if self._active is not None else self._clock.now()
            self._bridge.start_motion(
                linear_x_mps=spec.linear_x_mps,
                angular_z_radps=spec.angular_z_radps,
                deadline_s=started + spec.duration_s,
            )
        elif spec.high_level:
            self._bridge.send_high_level(spec.high_level)

    def _send_end(self, command: Command, spec: CommandSpec) -> None:
        self._bridge.end_motion()

    def _send_stop(self) -> None:
        self._bridge.stop()
