"""The console's state, without any web framework: one pipeline, one robot, one run at a time.

The web app (:mod:`pupper_bt.console.app`) calls this from its event loop; everything that can
block (a language model, Whisper, Graphviz, the run itself) happens in worker threads, so the page
keeps getting live frames and STOP is handled at once whatever the robot is doing.

A run is ``Pipeline.execute`` in a worker thread, ticked by an :class:`~pupper_bt.Executive` on
the robot's (wall) clock. ``request_stop()`` from any thread pre-empts it: it sets the session's
own flag (seen at the next tick even if the executive had not started yet) and wakes the
executive at once, which cancels the running command and calls ``backend.stop()``.
"""

from __future__ import annotations

import itertools
import logging
import tempfile
import threading
from dataclasses import dataclass, replace
from pathlib import Path

import py_trees
from py_trees.common import Status

from ..behaviours import CommandAction
from ..clock import Clock
from ..errors import InputError, PupperError
from ..history import append_record, default_history_path, fold_records
from ..karel import KarelPupper
from ..pipeline import Pipeline, Turn
from ..render import dot_source, render
from ..sanitize import sanitize_commands

__all__ = ["ConsoleSession", "ConsoleError", "PlanView", "node_ids"]

log = logging.getLogger("pupper_bt")

#: Plans kept for a later Run press; older ones are forgotten (and logged as not run).
MAX_PENDING = 20


class ConsoleError(PupperError):
    """A console request that cannot be honoured now (HTTP 409/404): the message says why."""

    def __init__(self, message: str, *, status_code: int = 409) -> None:
        super().__init__(message)
        self.status_code = status_code


def node_ids(root: py_trees.behaviour.Behaviour) -> list[tuple[str, py_trees.behaviour.Behaviour]]:
    """``[("n0", root), ...]`` in the order :func:`~pupper_bt.render.dot_source` numbers nodes,
    so a status can be painted onto the SVG's ``<title>n3</title>`` node."""
    found: list[tuple[str, py_trees.behaviour.Behaviour]] = []

    def visit(node: py_trees.behaviour.Behaviour) -> None:
        found.append((f"n{len(found)}", node))
        for child in node.children:
            visit(child)

    visit(root)
    return found


@dataclass(frozen=True)
class PlanView:
    """A planned turn as the page shows it (JSON-ready via :meth:`to_dict`)."""

    turn_id: int
    turn: Turn
    svg: str | None
    dot: str
    needs_confirmation: bool
    runnable: bool

    def to_dict(self) -> dict:
        record = self.turn.record()
        transcript = record.get("transcript")
        return {
            "turn_id": self.turn_id, "input": self.turn.input, "text": self.turn.text,
            "transcript": transcript, "parser": self.turn.parser, "raw": self.turn.raw,
            "commands": record["commands"], "rejected": record["rejected"],
            "reason": record["reason"], "refused": self.turn.plan.refused,
            "error": self.turn.error, "verified": getattr(self.turn, "verified", None),
            "needs_confirmation": self.needs_confirmation, "runnable": self.runnable,
            "svg": self.svg, "dot": self.dot,
        }


class ConsoleSession:
    """Plans, runs and stops for one console; safe to call from the event loop and threads.

    ``history``: the pipeline's utterance log path (None: the default; False: none, then the
    session keeps its records in memory). Only records appended after construction are shown.
    """

    def __init__(self, *, pipeline: Pipeline, clock: Clock) -> None:
        if not isinstance(pipeline.robot, KarelPupper):
            raise TypeError("the console needs a KarelPupper (it must be able to pre-empt runs)")
        self.pipeline = pipeline
        if pipeline.confirm is None:
            # An unverified plan runs only as the one the person pressed Run for (see confirm()).
            pipeline.confirm = self.confirm
        self.robot: KarelPupper = pipeline.robot
        self.robot.on_tick = self._on_tick
        self.clock = clock
        self._lock = threading.Lock()
        self._plan_lock = threading.Lock()
        self._ids = itertools.count(1)
        self._pending: dict[int, PlanView] = {}
        self._stop = threading.Event()
        self._worker: threading.Thread | None = None
        self._run: dict | None = None        # the live state of the current/last run
        self._confirmed: Turn | None = None  # the turn the person pressed Run for
        self._memory: list[dict] = []        # records, when there is no log file
        self._history_path: Path | None = None
        self._history_offset = 0

    # -- history ------------------------------------------------------------------------------
    def open(self) -> None:
        """Note where this session's part of the utterance log begins (call once at start-up)."""
        if self.pipeline.history is False:
            return
        self._history_path = (default_history_path() if self.pipeline.history in (None, True)
                              else Path(self.pipeline.history))
        try:
            self._history_offset = self._history_path.stat().st_size
        except OSError:
            self._history_offset = 0

    def history(self) -> list[dict]:
        """This session's utterances, oldest first, each ``{"index", "time", "text", "status", ...}``."""
        if self._history_path is None:
            records = list(self._memory)
        else:
            records = []
            try:
                with self._history_path.open("rb") as handle:
                    handle.seek(self._history_offset)
                    data = handle.read()
            except OSError:
                data = b""
            records = fold_records(data.decode("utf-8", "replace"))
        return [{"index": i, "time": r.get("time"), "input": r.get("input"), "text": r.get("text"),
                 "commands": r.get("commands") or [], "status": r.get("status"),
                 "reason": r.get("reason"), "error": r.get("error")} for i, r in enumerate(records)]

    def _log_unrun(self, turn: Turn, status: str) -> None:
        """A planned turn that never ran (refused, or superseded before Run) is logged all the same."""
        if self.pipeline.history is False:
            self._memory.append({**turn.record(), "status": status})
            return
        if turn.plan.refused or turn.error_kind == "input":
            self.pipeline.execute(turn, dry_run=True)  # logs it as REFUSED; nothing moves
            return
        append_record({**turn.record(), "status": status},
                      None if self.pipeline.history in (None, True) else self.pipeline.history)

    # -- planning (worker threads; nothing moves) ----------------------------------------------
    def plan_text(self, text: str) -> PlanView:
        with self._plan_lock:
            turn = self.pipeline.plan_text(text)
        return self._keep(turn)

    def plan_audio(self, data: bytes, *, suffix: str = ".webm") -> PlanView:
        """Transcribe an uploaded clip (any format PyAV decodes, e.g. the browser's webm/opus)."""
        with tempfile.TemporaryDirectory(prefix="pupper_bt-console-") as folder:
            path = Path(folder) / f"clip{suffix}"
            path.write_bytes(data)
            with self._plan_lock:
                if self.pipeline.transcriber is None:
                    raise ConsoleError("this console has no speech recognition: type the command",
                                       status_code=400)
                turn = self.pipeline.plan_audio(path)
        return self._keep(turn)

    def replay(self, index: int) -> PlanView:
        """A plan from this session's history, re-validated, waiting for Run (always asks)."""
        records = self.history()
        if not 0 <= index < len(records):
            raise ConsoleError(f"no utterance number {index} in this session's history", status_code=404)
        record = records[index]
        plan = sanitize_commands(list(record["commands"]))
        if record["status"] == "REFUSED" or not record["commands"] or plan.refused:
            raise ConsoleError("that utterance has no plan that can run: say it again instead",
                               status_code=400)
        turn = Turn("replay", record.get("text"), plan, parser="replay",
                    extra={"replay_of": record.get("time")})
        return self._keep(turn, always_ask=True)

    def _keep(self, turn: Turn, *, always_ask: bool = False) -> PlanView:
        root = self.pipeline.tree(turn)
        dot = dot_source(root)
        svg = _svg(root)
        runnable = turn.error_kind is None and not turn.plan.refused
        needs = always_ask or bool(getattr(turn, "needs_confirmation", False))
        view = PlanView(next(self._ids), turn, svg, dot, needs, runnable)
        if not runnable:
            self._log_unrun(turn, "REFUSED")
            return view
        with self._lock:
            self._pending[view.turn_id] = view
            dropped = [self._pending.pop(k) for k in sorted(self._pending)[:-MAX_PENDING]]
        for old in dropped:
            self._log_unrun(old.turn, "NOT_RUN")
        return view

    def close(self) -> None:
        """Stop the robot, wait for the run to end, log plans that were never run."""
        self.request_stop("the console is shutting down")
        worker = self._worker
        if worker is not None:
            worker.join(timeout=5)
        with self._lock:
            pending, self._pending = list(self._pending.values()), {}
        for view in pending:
            self._log_unrun(view.turn, "NOT_RUN")

    # -- running -------------------------------------------------------------------------------
    @property
    def running(self) -> bool:
        worker = self._worker
        return worker is not None and worker.is_alive()

    def run(self, turn_id: int, *, confirmed: bool) -> dict:
        """Start the pending plan ``turn_id`` in a worker thread; returns at once.

        ``confirmed``: the person pressed Run for this very plan. Without it ("run without
        asking") a plan that needs confirmation (an unverified model plan, a replay) is refused.
        """
        with self._lock:
            if self.running:
                raise ConsoleError("a plan is already running: wait for it or press STOP")
            view = self._pending.get(turn_id)
            if view is None:
                raise ConsoleError(f"plan {turn_id} is not waiting to run (already run or too old): "
                                   "say the command again", status_code=404)
            if view.needs_confirmation and not confirmed:
                raise ConsoleError("this plan must be confirmed: press Run")
            del self._pending[turn_id]
            self._stop.clear()
            ids = node_ids(self.pipeline.tree(view.turn))
            # A live dict in the turn's extra: the record logged at the end says who stopped it.
            console = {"stopped_by": None}
            turn = replace(view.turn, extra={**view.turn.extra, "console": console})
            self._run = {"turn_id": turn_id, "status": "RUNNING", "command": None, "index": None,
                         "count": len(view.turn.plan.commands), "time_left_s": None,
                         "nodes": {}, "reason": None, "events": [], "started_s": self.clock.now(),
                         "_ids": ids, "_console": console, "_active": None, "_active_s": 0.0}
            self._confirmed = turn if confirmed else None
            root = ids[0][1]
            self._worker = threading.Thread(target=self._execute, args=(turn, root),
                                            name=f"console-run-{turn_id}", daemon=True)
            self._worker.start()
        return {"turn_id": turn_id, "started": True}

    def confirm(self, turn: Turn) -> bool:
        """For ``Pipeline(confirm=...)``: True only for the plan the person pressed Run for."""
        return self._confirmed is not None and turn.input == self._confirmed.input and \
            turn.plan.names == self._confirmed.plan.names

    def _execute(self, turn: Turn, root) -> None:
        status, reason, events = "FAILURE", None, []
        try:
            done = self.pipeline.execute(turn, root=root)
            status = done.status or "FAILURE"
            record = done.record()
            reason, events = record["reason"] or done.error, record["events"]
        except PupperError as exc:
            reason = str(exc)
        except Exception as exc:  # never leave the page waiting: say what broke
            log.exception("console run failed")
            reason = f"the run failed ({type(exc).__name__}): see the console's log"
        finally:
            state = self._run
            if state is not None:
                stopped_by = state["_console"]["stopped_by"]
                if status == "PREEMPTED" and stopped_by:
                    reason = stopped_by
                self._run = {**state, "status": status, "reason": reason, "events": events,
                             "command": None, "time_left_s": None,
                             "nodes": self._statuses(state["_ids"])}

    @staticmethod
    def _statuses(ids) -> dict[str, str]:
        return {nid: node.status.value for nid, node in ids if node.status != Status.INVALID}

    def _on_tick(self, root) -> None:
        state = self._run
        if state is None:
            return
        if self._stop.is_set():  # a STOP that came before the robot's run began (the
            self.robot.request_stop()  # pipeline logs first): KarelPupper holds it from here
        now = self.clock.now()
        active = next((n for _, n in state["_ids"]
                       if isinstance(n, CommandAction) and n.status == Status.RUNNING), None)
        if active is not state["_active"]:
            state = {**state, "_active": active, "_active_s": now}
        command = time_left = index = None
        if active is not None:
            command, index = active.command.value, active.index
            time_left = max(0.0, active.spec.duration_s - (now - state["_active_s"]))
        self._run = {**state, "command": command, "index": index, "time_left_s": time_left,
                     "nodes": self._statuses(state["_ids"])}

    def request_stop(self, reason: str = "STOP pressed") -> bool:
        """Pre-empt the running plan (any thread, returns at once); True if a plan was running.

        With nothing running the robot is still sent ``stop()``: STOP always means stop."""
        state = self._run
        running = self.running
        if running and state is not None and state["_console"]["stopped_by"] is None:
            state["_console"]["stopped_by"] = reason
        self._stop.set()
        self.robot.request_stop()
        if not running:
            try:
                self.robot.backend.stop()
            except Exception:  # stop() must not raise; a broken backend must not break the page
                log.exception("stop failed")
        return running

    def snapshot(self) -> dict | None:
        """The current (or last) run as plain data for the live view."""
        state = self._run
        if state is None:
            return None
        return {k: v for k, v in state.items() if not k.startswith("_")}


def _svg(root) -> str | None:
    """The tree as SVG through the existing renderer (Graphviz), or None without Graphviz."""
    with tempfile.TemporaryDirectory(prefix="pupper_bt-console-") as folder:
        try:
            written = render(root, Path(folder) / "plan.svg")
        except InputError as exc:
            log.info("no SVG for the console: %s", exc)
            return None
        text = written[-1].read_text(encoding="utf-8")
    start = text.find("<svg")
    return text[start:] if start >= 0 else None
