"""The Pupper v3 backend (``--backend pupper-v3``, ``KarelPupper(mode="real")``): the robot's own interface.

Each command is carried out the way the robot's software expects (DESIGN 3.7, robot_profile.py) and
reported done only when the robot's own feedback agrees:

* **STAND**: ListControllers; if walking is off, SwitchController (strict) activates
  ``neural_controller`` and deactivates whatever else is active; ListControllers confirms it; then
  the fade-in (``stand_settle_s``). Already active: done at once.
* **A motion**: ListControllers first (walking must be active; after an animation it is re-stood
  first, otherwise FAILURE "say STAND first"); the Twist goes out at ``publish_hz`` for
  ``duration_s``; in the mux layout our input must be seen winning ``/cmd_vel_mux/active_source``;
  at the end ListControllers confirms walking is still active.
* **SIT and the config's postures and tricks**: the named animation on ``animation_select``; the
  animation's forward controllers must be seen active; done after its duration (there is no
  completion signal). The next motion re-stands.
* **STOP**: zero velocity (to a topic somebody listens on).

While any command runs: an e-stop on ``/emergency_stop`` (from anyone), another input winning the
mux (the joystick), or a stale IMU stream (the robot is gone) fails it: FAILURE, robot stopped,
reason in the record. Nothing here blocks a tick: service calls are polled (:mod:`..ros2.robot_link`).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import Any, Callable, Protocol

from ..clock import Clock
from ..commands import Command, CommandConfig, CommandSpec, load_config
from ..errors import BackendError
from ..robot_profile import PUPPER_V3, RobotProfile
from .base import ActionState, BaseBackend, Progress

__all__ = ["PupperV3Backend", "Link", "DEFAULT_CONNECT_TIMEOUT_S"]

STOP = Command.STOP

log = logging.getLogger("pupper_bt")

DEFAULT_CONNECT_TIMEOUT_S = 5.0
_RELIST_S = 0.25  # how often controller state is re-read while waiting for an animation to take over


class Link(Protocol):
    """What the backend needs from the robot (:class:`~pupper_bt.ros2.robot_link.RobotLink`)."""

    is_open: bool
    alive: bool

    def open(self) -> None: ...
    def wait_for_robot(self, timeout_s: float) -> None: ...
    def close(self) -> None: ...
    def move(self, *, linear_x_mps: float, angular_z_radps: float) -> None: ...
    def halt(self) -> None: ...
    def play_animation(self, name: str) -> None: ...
    def emergency_stop(self) -> None: ...
    def list_controllers(self) -> Any: ...
    def switch_controllers(self, *, activate: list[str], deactivate: list[str], strict: bool) -> Any: ...
    def observe(self) -> Any: ...


@dataclass
class _Run:
    """One command in progress: which step it is at and what has been observed."""

    command: Command
    spec: CommandSpec
    started_at: float
    step: str
    pending: Any = None
    step_at: float = 0.0
    estops_at_start: int = 0
    mux_won: bool = False
    done: bool = False
    failed: str | None = None
    after_stand: str = ""   # the step to go on with once a re-stand is done
    sent_at: float = 0.0    # when the animation was published: its duration counts from here
    listed_at: float = 0.0  # when controller state was last asked for (animation_wait)
    notes: list[str] = field(default_factory=list)


class PupperV3Backend(BaseBackend):
    """Drives a real Pupper v3 (or its emulator, ``python -m pupper_bt.emulator``) over ROS 2.

    ``config`` is made for the profile if it is not already (``config.for_robot("pupper-v3")``).
    ``link`` is the robot interface (default: a :class:`RobotLink` on ``clock``); tests pass a fake.
    ``echo`` (default None) receives one line per thing the robot was seen to do (the ``observed``
    list of :meth:`describe`): switches confirmed, animations started, failures.
    """

    name = PUPPER_V3

    def __init__(self, *, clock: Clock, config: CommandConfig | None = None, link: Link | None = None,
                 connect_timeout_s: float = DEFAULT_CONNECT_TIMEOUT_S,
                 echo: Callable[[str], None] | None = None) -> None:
        config = (config if config is not None else load_config()).for_robot(PUPPER_V3)
        super().__init__(clock=clock, config=config)
        assert config.robot is not None
        self.profile: RobotProfile = config.robot.profile
        if link is None:
            from ..ros2.robot_link import RobotLink

            link = RobotLink(clock=clock, profile=self.profile)
        self._link = link
        self._connect_timeout_s = connect_timeout_s
        self._run: _Run | None = None
        self._restand = False      # an animation left walking off: the next motion stands first
        self._estopped = False     # an e-stop was seen: only a person (the joystick) re-activates
        self.record: list[str] = []  # what the robot said, in order, for the report
        self._echo = echo

    @property
    def link(self) -> Link:
        return self._link

    def describe(self) -> dict[str, Any]:
        obs = self._link.observe() if self._link.is_open else None
        return {"pupper_v3": {
            "layout": self.profile.layout, "kill_safe": self.profile.kill_safe,
            "motion_topic": self.profile.motion_topic,
            "twists_published": getattr(self._link, "twists_published", None),
            "animations": list(getattr(self._link, "animations_published", [])),
            "active_source": obs.active_source if obs else None,
            "observed": list(self.record)}}

    # -- contract ---------------------------------------------------------------------------
    def connect(self) -> None:
        if self._link.is_open:
            return
        try:
            self._link.open()
            self._link.wait_for_robot(self._connect_timeout_s)
        except BaseException:
            self._link.close()
            raise
        log.info("pupper-v3: connected (%s)", self.profile.layout_note())

    def start(self, command: Command, spec: CommandSpec | None = None) -> None:
        command = Command(command)
        if not self._link.is_open:
            raise BackendError("the pupper-v3 backend is not connected: call connect() first")
        now = self._clock.now()
        self._events.append(command.spoken)
        self._active = None
        # The robot runs its own profile's spec, whatever config built the tree: a tree made from
        # the simulator's config must not walk it at 0.2 m/s (below its floor) or play a WAVE.
        own = self._config.commands.get(command)
        if own is not None and spec is not None and spec != own:
            log.warning("pupper-v3: %s runs as the robot's profile has it (%s), not as given",
                        command, own)
        run = self._run = _Run(command, own or spec or self._config.spec(STOP), now, step="",
                               step_at=now, estops_at_start=self._link.observe().estops)
        spec = run.spec
        if own is None:
            run.failed = self._config.refusal(command.value)
        elif spec.kind == "stop":
            self._link.halt()
            self._to(run, "stopped")
        elif spec.kind == "motion" or command is Command.STAND:
            self._list(run, "check")
        elif self.profile.animation(command.value) is not None:
            self._to(run, "animation")
        else:  # a high-level command this robot has no way to do: never a silent SUCCESS
            run.failed = (f"{command} has no animation on the pupper-v3 robot "
                          f"(robots.pupper-v3.commands.{command}.animation)")

    def poll(self, command: Command) -> Progress:
        run = self._run
        if run is None or run.command != command:
            return Progress(ActionState.FAILED, f"{command} is not running on the pupper-v3 backend")
        if run.failed is None and not run.done:
            try:
                self._advance(run)
            except Exception as exc:  # a broken link is a failed command, not a crash
                run.failed = f"the robot link failed: {exc}"
        if run.failed is not None:
            self._link.halt()
            self._note(f"{command}: FAILURE: {run.failed}")
            return Progress(ActionState.FAILED, run.failed)
        if run.done:
            return Progress(ActionState.DONE, "; ".join(run.notes))
        return Progress(ActionState.RUNNING)

    def cancel(self, command: Command) -> None:
        run = self._run
        if run is not None and run.step in ("animation_wait", "animation_play"):
            # Pupper v3 has no way to interrupt an animation; say so rather than pretend.
            self._note(f"{command}: pre-empted; the animation plays to its end (Pupper v3 "
                               "cannot interrupt one)")
        super().cancel(command)

    def emergency_stop(self) -> None:
        """The hard stop a person asked for: ``/emergency_stop`` damps the robot until a person
        re-activates it with the joystick. Safe to call at any time; never raises."""
        self._events.append("emergency stop")
        try:
            self._link.halt()
            self._link.emergency_stop()
        except Exception:
            log.exception("pupper-v3: emergency stop could not be sent")
        self._estopped = True

    def stop(self) -> None:
        super().stop()
        self._run = None

    def close(self) -> None:
        self._link.close()

    # -- the steps --------------------------------------------------------------------------
    def _to(self, run: _Run, step: str) -> None:
        run.step, run.step_at, run.pending = step, self._clock.now(), None

    def _list(self, run: _Run, step: str) -> None:
        self._to(run, step)
        run.pending = self._link.list_controllers()

    def _answer(self, run: _Run, what: str) -> Any:
        """The pending call's answer, None while it is still out; fails the run on a timeout."""
        pending = run.pending
        if pending is None:
            return None
        if not pending.done():
            if self._clock.now() - pending.issued_at > self.profile.answer_timeout_s:
                run.failed = (f"{what} did not answer within {self.profile.answer_timeout_s:g} s: "
                              "is the robot's controller_manager running?")
            return None
        result = pending.result()
        run.pending = None
        if result is None:
            run.failed = f"{what} failed: {pending.error}"
        return result

    def _hazard(self, run: _Run) -> str | None:
        """Why the robot can no longer be trusted to do this command, or None."""
        obs = self._link.observe()
        now = self._clock.now()
        if not self._link.alive:
            return "the ROS 2 link to the robot stopped: restart the command"
        if obs.estops > run.estops_at_start:
            self._estopped = True
            return (f"emergency stop on {self.profile.topics.emergency_stop}: the robot is damped "
                    "until a person re-activates it with the joystick")
        if obs.imu_at is None or now - obs.imu_at > self.profile.feedback_stale_s:
            age = "never" if obs.imu_at is None else f"{now - obs.imu_at:.1f} s ago"
            return (f"the robot stopped reporting (last IMU on {self.profile.topics.imu}: {age}): "
                    "is it powered and on the network?")
        if run.step == "move" and self.profile.layout == "mux":
            ours = self.profile.topics.mux_input
            source = obs.active_source
            fresh = obs.active_source_at is not None and obs.publishing_since is not None and (
                obs.active_source_at >= obs.publishing_since)
            if source == ours and fresh:
                run.mux_won = True
            elif source not in (None, ours, "none") and (fresh or run.mux_won):
                return (f"another input took over the robot ({self.profile.topics.active_source} = "
                        f"{source}): the joystick wins; the command was stopped")
            if not run.mux_won and now - run.step_at > self.profile.answer_timeout_s:
                return (f"our input {ours} never won cmd_vel_mux (active source: {source or 'unknown'}): "
                        "is cmd_vel_mux running, or is the joystick in use?")
        return None

    def _advance(self, run: _Run) -> None:
        if run.step == "stopped":
            if self._link.observe().motion_listeners == 0 and self.profile.layout == "mux":
                run.failed = f"nothing listens on {self.profile.motion_topic}: is cmd_vel_mux running?"
            else:
                run.done = True
            return
        hazard = self._hazard(run)
        if hazard is not None:
            run.failed = hazard
            return
        step = getattr(self, f"_step_{run.step}")
        step(run)

    def _note(self, line: str) -> None:
        self.record.append(line)
        if self._echo is not None:
            self._echo(f"[pupper-v3] {line}")

    def _send_stop(self) -> None:
        self._link.halt()

    def _walking_state(self, states: dict[str, str]) -> str:
        return states.get(self.profile.walking_controller, "not loaded")

    def _step_check(self, run: _Run) -> None:
        states = self._answer(run, self.profile.services.list_controllers)
        if states is None:
            return
        walking = self._walking_state(states)
        if walking == "active":
            self._restand = False
            if run.command is Command.STAND:
                run.notes.append(f"{self.profile.walking_controller} already active")
                run.done = True
            else:
                self._begin_motion(run)
            return
        if self._estopped:
            run.failed = (f"the robot was emergency-stopped ({self.profile.walking_controller} is "
                          f"{walking}): a person re-activates it with the joystick, then try again")
            return
        if run.command is not Command.STAND and not self._restand:
            run.failed = (f"{self.profile.walking_controller} is {walking}, not active: the robot "
                          "is not standing; say STAND first")
            return
        run.after_stand = "" if run.command is Command.STAND else "motion"
        active = [c for c in self.profile.deactivate_on_stand if states.get(c) == "active"]
        self._to(run, "switch")
        run.pending = self._link.switch_controllers(
            activate=[self.profile.walking_controller], deactivate=active, strict=True)
        self._note(f"switch_controller: activate {self.profile.walking_controller}"
                           + (f", deactivate {', '.join(active)}" if active else ""))

    def _step_switch(self, run: _Run) -> None:
        answer = self._answer(run, self.profile.services.switch_controller)
        if answer is None:
            return
        ok, message = answer
        if not ok:
            run.failed = (f"switch_controller refused to activate {self.profile.walking_controller}"
                          f"{': ' + message if message else ''}")
            return
        self._list(run, "confirm_stand")

    def _step_confirm_stand(self, run: _Run) -> None:
        states = self._answer(run, self.profile.services.list_controllers)
        if states is None:
            return
        walking = self._walking_state(states)
        if walking != "active":
            run.failed = (f"switch_controller answered ok but {self.profile.walking_controller} is "
                          f"{walking}")
            return
        self._note(f"{self.profile.walking_controller} active (confirmed by list_controllers)")
        self._restand = False
        self._to(run, "settle")

    def _step_settle(self, run: _Run) -> None:
        if self._clock.now() - run.step_at < self.profile.stand_settle_s:
            return
        if run.after_stand == "motion":
            self._begin_motion(run)
        else:
            run.done = True

    def _begin_motion(self, run: _Run) -> None:
        spec = run.spec
        self._link.move(linear_x_mps=spec.linear_x_mps, angular_z_radps=spec.angular_z_radps)
        self._to(run, "move")

    def _step_move(self, run: _Run) -> None:
        if self._clock.now() - run.step_at < run.spec.duration_s:
            return
        self._link.halt()
        if self.profile.layout == "mux" and not run.mux_won:
            run.failed = (f"our input {self.profile.topics.mux_input} was never seen winning "
                          "cmd_vel_mux: the robot may not have moved")
            return
        self._list(run, "confirm_motion")

    def _step_confirm_motion(self, run: _Run) -> None:
        states = self._answer(run, self.profile.services.list_controllers)
        if states is None:
            return
        walking = self._walking_state(states)
        if walking != "active":
            run.failed = f"{self.profile.walking_controller} became {walking} during the motion"
            return
        run.done = True

    def _step_animation(self, run: _Run) -> None:
        name = self.profile.animation(run.command.value) or ""
        if self._link.observe().animation_listeners == 0:
            run.failed = (f"nothing listens on {self.profile.topics.animation_select}: is "
                          "animation_controller_py running?")
            return
        self._link.halt()
        self._link.play_animation(name)
        self._restand = True
        self._note(f"animation {name}")
        self._list(run, "animation_wait")
        run.sent_at = run.listed_at = run.step_at

    def _step_animation_wait(self, run: _Run) -> None:
        """Until the animation's controllers are seen active (the animation node switches to them)."""
        if run.pending is None:
            if self._clock.now() - run.step_at > self.profile.answer_timeout_s:
                run.failed = (f"the animation did not start: {', '.join(self.profile.animation_controllers)}"
                              f" not active after {self.profile.answer_timeout_s:g} s (does the robot "
                              "have that animation? animation_controller_py ignores unknown names)")
                return
            if self._clock.now() - run.listed_at >= _RELIST_S:
                run.pending = self._link.list_controllers()
                run.listed_at = run.pending.issued_at
            return
        states = self._answer(run, self.profile.services.list_controllers)
        if states is None:
            return
        if all(states.get(c) == "active" for c in self.profile.animation_controllers):
            self._note(f"{', '.join(self.profile.animation_controllers)} active")
            run.step = "animation_play"  # keep step_at: the duration counts from the publish

    def _step_animation_play(self, run: _Run) -> None:
        if self._clock.now() - run.sent_at >= run.spec.duration_s:
            run.done = True
