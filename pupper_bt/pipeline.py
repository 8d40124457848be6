"""One utterance, end to end, with its record: the loop every front end (CLI, lab scripts, console,
listen mode, your robot program) runs, and the one way from language to a robot.

    pipeline = Pipeline(parser=RuleParser(), robot=KarelPupper("mock"))
    turn = pipeline.say("turn left and sit")        # plan, execute, log
    turn.status, turn.plan.names, turn.report.events

A front end that wants to show the plan before the robot moves calls the steps itself:
``turn = pipeline.plan_text(text)`` (the guard's decision), ``turn = pipeline.permit(turn)`` (asks
the person about a plan the grammar could not verify, or refuses it), show it, then
``pipeline.execute(turn)``. Whatever happens (refusal, parser failure, bad audio, Ctrl+C)
``execute()`` appends the turn's record to the utterance log before returning or re-raising, so
nothing said is ever lost.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable

import py_trees

from .compiler import clean_utterance
from .errors import HistoryError, InputError, ParserError, PupperError
from .executive import ExecutionReport
from .guard import Decision, SafetyGuard
from .hints import flag_hint
from .history import append_record, new_record_id, utterance_record
from .karel import KarelPupper
from .parsers.base import Parser
from .sanitize import Plan

__all__ = ["Turn", "Pipeline", "DEFAULT_UNVERIFIED_HINT"]

log = logging.getLogger("pupper_bt")

#: What a refusal of an unconfirmed plan tells the person to do (where the running program has
#: --allow-unverified, a model's plan's refusal names it too: see pupper_bt.hints).
DEFAULT_UNVERIFIED_HINT = "run it at a terminal to be asked, or say it in the words the robot knows"


@dataclass(frozen=True)
class Turn:
    """Everything one utterance became. ``status`` is None until executed; ``error`` is a one-line
    message when something went wrong (``error_kind``: "input", "parser" or "backend")."""

    input: str
    text: str | None
    plan: Plan
    parser: str | None = None
    raw: str | None = None
    transcript: Any = None
    status: str | None = None
    report: ExecutionReport | None = None
    error: str | None = None
    error_kind: str | None = None
    extra: dict = field(default_factory=dict)
    decision: Decision | None = None  # the guard's decision, for parsed text

    @property
    def verified(self) -> bool | None:
        """True: the plan is a verified rule reading (or agrees with one); False: the grammar
        could not verify the request; None: nothing to verify (a tree file, unusable input)."""
        return None if self.decision is None else self.decision.verified

    @property
    def needs_confirmation(self) -> bool:
        """An unverified plan that would move the robot and nobody has been asked about yet."""
        return self.decision is not None and self.decision.needs_confirmation \
            and self.error_kind is None and "confirmation" not in self.extra

    def record(self) -> dict:
        """The JSON-ready record (the CLI's --json object and the utterance log's line)."""
        report = self.report
        return utterance_record(
            input=self.input, text=self.text, transcript=self.transcript, parser=self.parser,
            raw=self.raw, commands=self.plan.names, rejected=self.plan.rejected,
            reason=self.plan.reason or (report.reason if report and report.reason else None),
            status=self.status, events=report.events if report else (),
            outcomes=[
                {"command": o.command.value, "status": o.status, "reason": o.reason,
                 "elapsed_s": round(o.elapsed_s, 3)} for o in report.outcomes
            ] if report else (),
            error=self.error,
            **(self.decision.record() if self.decision is not None else {"verified": None}),
            **self.extra,
        )


class Pipeline:
    """Parser + robot (+ transcriber) + utterance log, passed in at construction.

    ``history``: a path for the utterance log, None for the default location, False for none.
    ``transcriber``: anything with ``transcribe(path) -> Transcript`` (needed only for audio).
    ``confirm``: ``confirm(turn) -> bool``, asked once before a plan the grammar could not verify
    runs (an interactive front end shows ``turn.decision.question`` and asks the person); without
    it such a plan is refused with ``unverified_hint``. ``allow_unverified`` runs a language
    model's unverified plan without asking (the veto and the config's limits still apply); the
    rules' partial reading of a request is never run without a person's yes. The guard is built
    here: a config whose phrases read as a veto is a ConfigError now, before anything is said.
    """

    def __init__(
        self,
        *,
        parser: Parser | None,
        robot: KarelPupper,
        transcriber: Any = None,
        history: str | Path | None | bool = None,
        confirm: Callable[[Turn], bool] | None = None,
        allow_unverified: bool = False,
        unverified_hint: str = DEFAULT_UNVERIFIED_HINT,
    ) -> None:
        self.parser = parser
        self.robot = robot
        self.transcriber = transcriber
        self.history = history
        self.confirm = confirm
        self.allow_unverified = allow_unverified
        self.unverified_hint = unverified_hint
        self.last_turn: Turn | None = None
        self.guard = SafetyGuard(config=robot.config)

    # -- planning (nothing moves) -------------------------------------------------------------
    def plan_text(self, text: str | bytes, *, input: str = "text", transcript: Any = None) -> Turn:
        """The guard's decision for ``text`` as a turn (nothing runs, nobody is asked yet)."""
        shown = text[:200] if isinstance(text, str) else None  # kept even if refused, bounded
        try:
            text = clean_utterance(text)
        except InputError as exc:
            return Turn(input, shown, Plan.stop(str(exc)), transcript=transcript, error=str(exc),
                        error_kind="input")
        if self.parser is None:
            raise ValueError("this pipeline has no parser: pass parser= to plan text")
        try:
            decision = self.guard.decide(text, self.parser)
        except ParserError as exc:
            return Turn(input, text, Plan.stop(f"parser failed: {exc}"), parser=self.parser.name,
                        transcript=transcript, error=str(exc), error_kind="parser")
        if decision.plan.refused:
            log.info("plan refused (%s): %r -> %r", decision.plan.reason, text, decision.raw[:200])
        return Turn(input, text, decision.plan, parser=decision.stage, raw=decision.raw,
                    transcript=transcript, decision=decision)

    def plan_audio(self, path: str | Path) -> Turn:
        """Transcribe, then plan the words. Audio that was not understood is a STOP, never a guess."""
        if self.transcriber is None:
            raise ValueError("this pipeline has no transcriber: pass transcriber= to plan audio")
        try:
            transcript = self.transcriber.transcribe(path)
        except InputError as exc:
            return Turn("audio", None, Plan.stop(str(exc)), parser=self.parser_name, error=str(exc),
                        error_kind="input")
        if not transcript.understood:
            why = getattr(transcript, "problem", None)
            return Turn("audio", transcript.text, Plan.stop(
                f"didn't catch that{f' ({why})' if why else ''}: speak clearly and try again, "
                "or type the command"), parser=self.parser_name, transcript=transcript)
        return self.plan_text(transcript.text, input="audio", transcript=transcript)

    @property
    def parser_name(self) -> str | None:
        return self.parser.name if self.parser is not None else None

    def plan_commands(self, plan: Plan, *, name: str, input: str = "tree") -> Turn:
        """A plan written by a person (a tree file, names typed for the bridge): no parser, but
        the same limits as language (max_commands, the motion budget)."""
        return Turn(input, None, self.guard.admit(plan), parser=input, extra={input: name})

    def tree(self, turn: Turn, *, name: str = "plan") -> py_trees.behaviour.Behaviour:
        return self.robot.build(turn.plan, name=name)

    def permit(self, turn: Turn) -> Turn:
        """The turn as it may run: a plan the grammar could not verify is asked about once
        (``confirm``), allowed (``allow_unverified``) or refused with the reason; any other turn
        is returned as it is. Safe to call again: a turn is asked about only once."""
        if not turn.needs_confirmation or turn.plan.refused:
            return turn
        names = ", ".join(turn.plan.names)
        question = turn.decision.question if turn.decision is not None else f"Unverified: {names}."
        from_model = turn.decision is not None and turn.decision.stage != "rules"
        if self.allow_unverified and from_model:
            return replace(turn, extra={**turn.extra, "confirmation": "allowed without asking"})
        if self.confirm is None:
            allow = flag_hint("--allow-unverified", ", or pass --allow-unverified") if from_model else ""
            answer, why = "not asked", f"nobody could confirm it: {self.unverified_hint}{allow}"
        else:
            answer = "yes" if self.confirm(turn) else "no"
            why = "it was not confirmed"
        extra = {**turn.extra, "confirmation": answer}
        if answer == "yes":
            return replace(turn, extra=extra)
        log.info("unverified plan %s from %s not run: %s", names, turn.parser, why)
        return replace(turn, extra=extra, plan=Plan.stop(f"{question[:-1]}; not run: {why}"))

    # -- execution ---------------------------------------------------------------------------
    def execute(
        self,
        turn: Turn,
        *,
        root: py_trees.behaviour.Behaviour | None = None,
        dry_run: bool = False,
        before_run: Callable[[], None] | None = None,
    ) -> Turn:
        """Run the turn's plan (unless its input was unusable or ``dry_run``), log it, return it.

        Unusable input never reaches the robot; a refused plan runs its STOP; a plan nobody
        confirmed is refused (see :meth:`permit`); every plan is admitted against the config's
        limits once more. Ctrl+C and backend errors are logged, then re-raised (the executive has
        already stopped the robot).

        Write-ahead: before anything runs on the robot, the turn is logged with status STARTED
        and its ``id``; the outcome follows under the same ``id``. HistoryError if that first
        record cannot be written: then nothing has moved.
        """
        if "id" not in turn.extra:
            turn = replace(turn, extra={**turn.extra, "id": new_record_id()})
        if turn.error_kind != "input" and not dry_run and self.history is not False:
            try:
                append_record({**turn.record(), "status": "STARTED"}, self._history_path, strict=True)
            except HistoryError as exc:
                self.last_turn = replace(turn, status="REFUSED", error=str(exc), error_kind="history")
                raise
        try:
            if turn.error_kind == "input":
                turn = replace(turn, status="REFUSED")
            elif dry_run:
                turn = replace(turn, status="REFUSED" if turn.plan.refused else "DRY_RUN")
            else:
                asked = turn.plan
                turn = self.permit(turn)
                admitted = self.guard.admit(turn.plan)  # the last check: whoever built the turn
                if admitted is not turn.plan:
                    turn = replace(turn, plan=admitted)
                if turn.plan is not asked:
                    root = None  # a tree built for the refused plan must never run
                if before_run is not None:
                    before_run()
                report = self.robot.run_tree(root if root is not None else self.tree(turn))
                extra = {**turn.extra, **self.robot.backend.describe()}
                status = "REFUSED" if turn.plan.refused else report.status
                turn = replace(turn, status=status, report=report, extra=extra)
        except KeyboardInterrupt:
            turn = replace(turn, status="PREEMPTED", error="interrupted: the robot was stopped",
                           report=self.robot.last_report)
            raise
        except PupperError as exc:
            turn = replace(turn, status="FAILURE", error=str(exc), error_kind="backend")
            raise
        finally:
            self.last_turn = turn
            self._log(turn)
        return turn

    def say(self, text: str) -> Turn:
        return self.execute(self.plan_text(text))

    def hear(self, path: str | Path) -> Turn:
        return self.execute(self.plan_audio(path))

    def _log(self, turn: Turn) -> None:
        if self.history is False:
            return
        record = turn.record()
        if turn.status == "PREEMPTED" and not record["events"]:
            record["events"] = list(self.robot.events_this_run)
        append_record(record, self._history_path)

    @property
    def _history_path(self) -> str | Path | None:
        return None if self.history in (None, True, False) else self.history
