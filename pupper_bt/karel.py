"""The lab's KarelPupper API: one method per command, each run to completion through a tree.

``KarelPupper(mode="mock")`` prints ``[MOCK PUPPER] ...``; ``mode="sim"`` drives the ROS 2 simulator
(``python -m pupper_bt.sim``) through the ROS 2 bridge backend; ``mode="real"`` drives a real Pupper v3
through its own interface (the ``pupper-v3`` backend and the config's ``robots.pupper-v3`` profile:
walking controller, cmd_vel_mux, animations; see the README's "On the real robot" first). Every method, and
:func:`execute_commands`, goes through ``build_tree()`` and the ``Executive``, so the lab's scripts
get the same timeouts, STOP fallbacks and always-stop-on-exit as the CLI.
"""

from __future__ import annotations

import logging
from dataclasses import replace
from typing import Callable, Iterable, Literal

from .backends import make_backend
from .backends.base import Backend, ensure_stopped
from .clock import Clock, FakeClock, MonotonicClock
from .commands import Command, CommandConfig, load_config
from .compiler import build_tree
from .errors import InputError
from .executive import ExecutionReport, Executive
from .sanitize import Plan

__all__ = ["KarelPupper", "execute_commands", "MODES"]

log = logging.getLogger("pupper_bt")

MODES = ("mock", "sim", "real")
Mode = Literal["mock", "sim", "real"]


class KarelPupper:
    """A robot you call methods on: ``robot.stand(); robot.move_forward(); robot.sit()``.

    A command the config adds has its method too (LIE_DOWN: ``robot.lie_down()``), and
    ``robot.do("LIE_DOWN")`` runs any enabled command by name.

    On the real robot (``mode="real"``) each method's plan is shown with its travel and rotation
    and runs only after a person's yes: ``ask(question) -> bool`` (``question.plan``) asks it,
    by default y/N at the terminal; without one the call is refused (InputError) before anything
    connects.

    Each call blocks until the command finished, failed or timed out, and returns its
    ExecutionReport. Nothing is connected until the first command (constructors have no side
    effects). Mock mode runs in simulated time, so it prints at once; sim and real run in real time.
    """

    def __init__(
        self,
        mode: Mode = "mock",
        *,
        config: CommandConfig | None = None,
        clock: Clock | None = None,
        backend: Backend | None = None,
        echo: Callable[[str], None] | None = print,
        namespace: str = "",
        rate_hz: float = 20.0,
        ask: Callable[[object], bool] | None = None,
    ) -> None:
        if mode not in MODES:
            raise ValueError(f"mode must be one of {', '.join(MODES)}, not {mode!r}")
        self.mode = mode
        config = config if config is not None else load_config()
        # The real robot runs the config as its profile has it (speeds within its band, animations).
        self.config = config.for_robot("pupper-v3") if mode == "real" and backend is None else config
        self.clock = clock if clock is not None else (FakeClock() if mode == "mock" else MonotonicClock())
        if backend is None:
            if mode == "mock":
                backend = make_backend("mock", clock=self.clock, config=self.config, echo=echo)
            elif mode == "real":
                backend = make_backend("pupper-v3", clock=self.clock, config=self.config)
            else:
                backend = make_backend("ros2", clock=self.clock, config=self.config, namespace=namespace)
        self.backend = backend
        self._rate_hz = rate_hz
        self._ask = ask
        self._supervisor = None  # real mode: made at the first plan that needs a person's yes
        self._connected = False
        self._first_event = 0
        self.last_report: ExecutionReport | None = None
        self._executive: Executive | None = None

    def build(self, commands: Plan | Iterable[Command | str], *, name: str = "plan"):
        """The tree for ``commands`` on this robot (nothing runs: trees are built without side effects)."""
        return build_tree(commands, backend=self.backend, clock=self.clock, config=self.config, name=name)

    def run(self, commands: Plan | Iterable[Command | str]) -> ExecutionReport:
        """Run ``commands`` (already validated) as one plan; the robot ends stopped on any failure.

        The plan keeps the config's limits as every plan does (max_commands, the motion budget:
        :func:`pupper_bt.guard.admit`); one that breaks them runs only STOP and reports FAILURE
        with the reason."""
        from .guard import admit  # the guard reads the rule grammar: loaded on first use

        plan = commands if isinstance(commands, Plan) else Plan.of(commands)
        root = self.build(plan)  # a command the config does not enable: ConfigError, nothing runs
        admitted = self._supervised(admit(plan, config=self.config))
        report = self.run_tree(root if admitted is plan else self.build(admitted))
        if admitted is not plan and not plan.refused:
            report = replace(report, status="FAILURE", reason=admitted.reason or "")
        return report

    def _supervised(self, plan: Plan) -> Plan:
        """On the real robot a person says yes to every plan the methods run, as the lab's scripts
        and the CLI have them do (:class:`~pupper_bt.supervise.Supervisor`): ``robot.stand()`` shows
        the plan with its travel and rotation and asks y/N; a no runs STOP. With nobody to ask (stdin
        not a terminal, no ``ask``), InputError before the robot is reached. Front ends that ask
        about a whole turn themselves run it with :meth:`run_tree`, which does not ask again."""
        if self.mode != "real":
            return plan
        from .supervise import NOT_INTERACTIVE, Supervisor, plan_needs_asking

        if not plan_needs_asking(plan):
            return plan
        if self._supervisor is None:
            from .confirm import TerminalConfirm

            if self._ask is None and not TerminalConfirm.available():
                log.info("real robot refused: %s", NOT_INTERACTIVE)
                raise InputError(NOT_INTERACTIVE)
            self._supervisor = Supervisor(config=self.config, ask=self._ask)
        return self._supervisor.review_plan(plan)

    #: Called with the root after every tick of a run, in the thread that runs it (a live
    #: display, e.g. the web console's); keep it cheap. Set it on the instance.
    on_tick: Callable[[object], None] | None = None
    # A stop asked for during this run; re-asserted on every tick (see request_stop()).
    _stop_pending = False

    def connect(self) -> None:
        """Reach the robot now (the ROS 2 backend waits for a subscriber); idempotent.

        ``run_tree`` does it on first use; a front end calls it at start-up to fail early."""
        if not self._connected:
            self.backend.connect()
            self._connected = True

    def run_tree(self, root) -> ExecutionReport:
        """Tick ``root`` to completion; connects to the robot on first use."""
        self.connect()
        self._first_event = len(self.backend.events)
        self.last_report = None
        self._stop_pending = False
        executive = Executive(backend=self.backend, clock=self.clock, rate_hz=self._rate_hz,
                              on_tick=self._ticked)
        self._executive = executive
        try:
            report = executive.run(root)
        finally:
            self._executive = None
            self._stop_pending = False
        self.last_report = report
        if not report.ok:
            log.warning("plan %s: %s", report.status, report.reason)
        return report

    def _ticked(self, root) -> None:
        executive = self._executive
        if self._stop_pending and executive is not None:
            # The executive forgets requests made before its loop began; this one must hold.
            executive.request_stop()
        on_tick = self.on_tick
        if on_tick is not None:
            on_tick(root)

    def request_stop(self) -> bool:
        """Pre-empt the plan running in another thread (a spoken "stop", the console's STOP);
        True if one was running, False if no run was in progress (nothing is sent then).

        Safe from any thread, returns at once: it wakes the tick loop, which cancels the running
        command and stops the robot. A request that lands before the executive's first tick is
        kept and applied right after it, so it is never lost."""
        executive = self._executive
        if executive is None:
            return False
        self._stop_pending = True
        executive.request_stop()
        return True

    @property
    def events_this_run(self) -> tuple[str, ...]:
        """What the robot was told during the latest run, even if it was interrupted."""
        return tuple(self.backend.events[self._first_event:])

    def do(self, command: Command | str) -> ExecutionReport:
        """Run one command by name, built-in or added by the config: ``robot.do("LIE_DOWN")``.

        ``lie_down`` and ``"lie down"`` name it too. A name the config does not enable is a
        ConfigError (one line) and nothing runs, as for :meth:`run`."""
        return self.run([_command_name(command)])

    def __getattr__(self, name: str) -> Callable[[], ExecutionReport]:
        # robot.lie_down() for a command the config adds, as robot.sit() is for SIT: the same
        # method style for every command, with no code for any one of them. Only attributes
        # Python did not find land here, so the methods below always win.
        config = self.__dict__.get("config")
        if config is not None and not name.startswith("_") and config.is_enabled(name.upper()):
            return lambda: self.do(name)
        raise AttributeError(f"KarelPupper has no method {name!r} (and the commands config no "
                             f"command {name.upper()})")

    def stand(self) -> ExecutionReport:
        return self.run([Command.STAND])

    def sit(self) -> ExecutionReport:
        return self.run([Command.SIT])

    def wave(self) -> ExecutionReport:
        return self.run([Command.WAVE])

    def move_forward(self) -> ExecutionReport:
        return self.run([Command.MOVE_FORWARD])

    def move_backward(self) -> ExecutionReport:
        return self.run([Command.MOVE_BACKWARD])

    def turn_left(self) -> ExecutionReport:
        return self.run([Command.TURN_LEFT])

    def turn_right(self) -> ExecutionReport:
        return self.run([Command.TURN_RIGHT])

    def stop(self) -> ExecutionReport:
        return self.run([Command.STOP])

    def close(self) -> None:
        """Release the backend, stopping the robot first unless the last run ended cleanly
        (a finished plan has already brought every motion to zero). Safe to call twice."""
        if self._connected:
            if self.last_report is None or not self.last_report.ok:
                ensure_stopped(self.backend)
            self.backend.close()
            self._connected = False

    def __enter__(self) -> "KarelPupper":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _command_name(command: Command | str) -> str:
    if isinstance(command, Command):
        return command.value
    return "_".join(str(command).split()).upper()


def execute_commands(robot: KarelPupper, commands: Plan | Iterable[Command | str]) -> ExecutionReport:
    """The lab's ``execute_commands(robot, commands)``: run validated commands as one tree."""
    return robot.run(commands)
