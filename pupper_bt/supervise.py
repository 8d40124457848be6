"""Supervision on the real robot: every plan is shown with what it will do and needs a person's yes.

On ``--backend pupper-v3`` (and the lab's ``--mode real``) no plan runs unasked, verified or not:

    On the real robot: STAND, MOVE_FORWARD, SIT - travel 0.40 m, rotation 0.00 rad (budget 2 m, 12.6 rad), about 13.9 s
    Run STAND, MOVE_FORWARD, SIT? [y/N]

There is no shortcut (``--allow-unverified`` is refused there) and a run nobody can answer (stdin
not a terminal) is refused before anything connects, with :data:`NOT_INTERACTIVE`. A plan that
is only STOP, or was refused, is not asked about: it stops the robot, which is always allowed.
"""

from __future__ import annotations

import logging
import sys
from dataclasses import dataclass, field, replace
from typing import Any, Callable, TextIO

from .commands import CommandConfig
from .errors import InputError
from .hints import flag_hint
from .sanitize import Plan

__all__ = ["Supervisor", "plan_summary", "plan_needs_asking", "check_real_run", "real_robot_only", "NOT_INTERACTIVE",
           "NO_SHORTCUT", "NO_LISTENING", "SUPERVISED_KEY"]

log = logging.getLogger("pupper_bt")

NOT_INTERACTIVE = ("the real robot runs only with a person at the terminal to confirm each plan "
                   "(stdin is not a terminal): run it interactively")
NO_SHORTCUT = ("unverified plans are never run without asking on the real robot: a person "
               "confirms every plan there")
NO_LISTENING = ("listening is not available on the real robot yet: a person confirms every plan "
                "there; say one command at a time")
#: The turn's ``extra`` key the answer is recorded under ("yes" / "no").
SUPERVISED_KEY = "supervised"


def plan_summary(names: list[str], config: CommandConfig) -> str:
    """``STAND, MOVE_FORWARD - travel 0.40 m, rotation 0.00 rad (budget ...), about 3.0 s``."""
    specs = [config.spec(name) for name in names]
    travel_m = sum(abs(s.linear_x_mps) * s.duration_s for s in specs)
    rotation_rad = sum(abs(s.angular_z_radps) * s.duration_s for s in specs)
    duration_s = sum(s.duration_s for s in specs)
    budget = [f"{value:g} {unit}" for value, unit in (
        (getattr(config, "max_travel_m", None), "m"), (getattr(config, "max_rotation_rad", None), "rad"))
        if value is not None]
    return (f"{', '.join(names)} - travel {travel_m:.2f} m, rotation {rotation_rad:.2f} rad"
            + (f" (budget {', '.join(budget)})" if budget else "") + f", about {duration_s:.1f} s")


class Supervisor:
    """Asks before each plan on the real robot. ``ask(turn) -> bool`` is the question itself
    (default: :class:`~pupper_bt.confirm.TerminalConfirm`, y/N, default no); ``out`` gets the
    summary line (default stderr)."""

    def __init__(self, *, config: CommandConfig, ask: Callable[[Any], bool] | None = None,
                 out: TextIO | None = None) -> None:
        if ask is None:
            from .confirm import TerminalConfirm

            ask = TerminalConfirm()
        self._config = config
        self._ask = ask
        self._out = out

    def review(self, turn: Any) -> Any:
        """The turn as it may run: unchanged (marked ``supervised: yes``) if the person said yes,
        else a STOP saying it was not confirmed. Refusals and a bare STOP are not asked about."""
        if not plan_needs_asking(turn.plan) or getattr(turn, "error_kind", None):
            return turn
        if self._asked(turn):
            return replace(turn, extra={**turn.extra, SUPERVISED_KEY: "yes"})
        return replace(turn, extra={**turn.extra, SUPERVISED_KEY: "no"}, plan=_not_confirmed(turn.plan))

    def review_plan(self, plan: Plan) -> Plan:
        """For a plan with no turn around it (``KarelPupper(mode="real")``'s ``robot.stand()``):
        the plan if the person said yes, else a STOP saying it was not confirmed."""
        if not plan_needs_asking(plan):
            return plan
        return plan if self._asked(_PlanQuestion(plan=plan)) else _not_confirmed(plan)

    def _asked(self, turn: Any) -> bool:
        out = self._out if self._out is not None else sys.stderr
        print(f"On the real robot: {plan_summary(turn.plan.names, self._config)}", file=out, flush=True)
        if self._ask(turn):
            return True
        log.info("plan %s not confirmed by the person supervising the robot", turn.plan.names)
        return False

    @staticmethod
    def confirmed(turn: Any) -> bool:
        """For ``Pipeline(confirm=...)``: an unverified plan runs only if the person said yes here
        (so they are asked once, not twice)."""
        return turn.extra.get(SUPERVISED_KEY) == "yes"


@dataclass(frozen=True)
class _PlanQuestion:
    """What the question reads of a turn (:class:`~pupper_bt.confirm.TerminalConfirm`), for a plan alone."""

    plan: Plan
    decision: Any = None
    extra: dict = field(default_factory=dict)


def plan_needs_asking(plan: Plan) -> bool:
    """A refusal or a bare STOP only stops the robot, which is always allowed."""
    return not plan.refused and plan.names != ["STOP"]


def _not_confirmed(plan: Plan) -> Plan:
    return Plan.stop(f"not confirmed ({', '.join(plan.names)}): on the real robot a person says yes "
                     "to every plan")


def check_real_run(*, allow_unverified: bool, interactive: bool) -> None:
    """InputError (one line) unless a person can supervise this run; before anything connects."""
    if allow_unverified:
        raise InputError(flag_hint("--allow-unverified", "--allow-unverified is not accepted on the "
                                   "real robot: a person confirms every plan there", NO_SHORTCUT))
    if not interactive:
        raise InputError(NOT_INTERACTIVE)


def real_robot_only(*, backend: str, emergency_stop: bool, config_path: Any = None) -> int:
    """The CLI's ``--emergency-stop`` (the hard stop a person asks for: ``/emergency_stop`` on the
    real robot, damped until a person re-activates it) and its refusal to listen on the robot.
    Prints one line on stderr; returns the exit code."""
    from .backends import make_backend
    from .clock import MonotonicClock
    from .commands import load_config
    from .errors import PupperError
    from .terminal import error_line

    try:
        if backend != "pupper-v3":
            raise InputError(flag_hint("--emergency-stop", "--emergency-stop needs --backend "
                                       "pupper-v3 (the simulators have no e-stop: say stop)",
                                       "an emergency stop needs the real robot (pupper-v3)"))
        if not emergency_stop:
            raise InputError(NO_LISTENING)
        robot = make_backend("pupper-v3", clock=MonotonicClock(), config=load_config(config_path))
        robot.connect()
        try:
            robot.emergency_stop()
        finally:
            robot.close()
    except PupperError as exc:
        print(f"error: {error_line(str(exc))}", file=sys.stderr, flush=True)
        return 2
    print(f"emergency stop sent on {robot.profile.topics.emergency_stop}: the robot stays damped "
          "until a person re-activates it with the joystick", file=sys.stderr, flush=True)
    return 0
