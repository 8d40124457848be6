"""The lab's tables that need live parts: speech (espeak-ng + faster-whisper) and the ROS 2 simulator.

Split from :mod:`pupper_bt.evaluate` so the text table needs neither. Speech for a case is a wav
file named after it in ``--wav-dir`` (``turn_left_and_sit.wav``) or, without one, synthesized with
espeak-ng. The simulator column says what the simulator itself reported on ``/pupper/sim_state``
before and after the plan the guard allowed ran (through the same
:class:`~pupper_bt.pipeline.Pipeline` as every front end): pose change, state change, and whether
any motion arrived. Nothing else is sent: a robot left sitting by one row stays sitting, and the
next row says that its motion was ignored.
"""

from __future__ import annotations

import argparse
import logging
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Sequence

from ..commands import CommandConfig
from ..errors import BackendError, InputError, PupperError
from ..kinematics import Segment, wrap_angle
from ..parsers.base import Parser
from . import Answer, Case, VoiceRow, _Asker, evaluate_voice, evaluation_pipeline, run_on, voice_table

__all__ = ["synthesize", "describe_change", "SimObserver", "run_live_tables"]

log = logging.getLogger("pupper_bt")

_SETTLE_STATES = 2          # simulator reports to wait for after a plan (10 Hz by default)
_SETTLE_TIMEOUT_S = 2.0


def slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "_", text.lower()).strip("_")[:60] or "case"


def synthesize(text: str, path: Path, *, voice: str = "en-us") -> Path:
    """Speak ``text`` into a 16-bit wav with espeak-ng (Debian package espeak-ng)."""
    if shutil.which("espeak-ng") is None:
        raise InputError("espeak-ng is not installed (apt-get install espeak-ng), or pass --wav-dir")
    result = subprocess.run(["espeak-ng", "-v", voice, "-w", str(path), text],
                            capture_output=True, text=True, timeout=60, check=False)
    if result.returncode != 0 or not path.exists():
        raise InputError(f"espeak-ng failed for voice {voice!r}: {result.stderr.strip()[:200]}")
    return path


def _signed(value: float) -> str:
    """``+0.20``; never ``-0.00``."""
    return f"{0.0 if abs(value) < 0.005 else value:+.2f}"


def _segment_text(seg: Segment) -> str:
    if seg.kind == "high_level":
        gesture = seg.duration_s or 0.0
        return f"received {seg.label}" + (f" ({gesture:.1f} s gesture)" if gesture > 0 else "")
    if seg.kind == "ignored":
        return f"{seg.label} ignored: {seg.reason}"
    return (f"{seg.label}: forward {_signed(seg.forward_m)} m, left {_signed(seg.left_m)} m, "
            f"turn {_signed(seg.turn_rad)} rad")


def describe_change(before: dict | None, after: dict | None,
                    segments: Sequence[Segment] | None = None) -> str:
    """What the simulator did between two of its state reports, in the lab table's words.

    First each command as the simulator saw it (``segments``): a motion's displacement in the
    robot's frame at its start (``MOVE_FORWARD: forward +0.20 m, left +0.00 m, turn +0.00 rad``),
    ``received SIT`` for a high-level command, ``MOVE_FORWARD ignored: sitting``; then the change
    of the world pose (``pose x +0.20 m, y +0.00 m``, ``theta +0.80 rad``, wrapped), the state
    change, and ``no motion received`` when no non-zero velocity arrived. Counts come from the
    simulator's untruncated counters, so a long session reports as truthfully as a short one.
    """
    if after is None:
        return "(no report from the simulator: is python -m pupper_bt.sim running?)"
    before = before or {}
    parts = [_segment_text(seg) for seg in segments or ()]
    if segments is None:  # a simulator without segments: name what arrived from the counts
        was, now = before.get("high_level_counts", {}), after.get("high_level_counts", {})
        parts += [f"received {name}" + (f" x{now[name] - was.get(name, 0)}"
                                        if now[name] - was.get(name, 0) > 1 else "")
                  for name in sorted(now) if now[name] > was.get(name, 0)]
    dx = after.get("x_m", 0.0) - before.get("x_m", 0.0)
    dy = after.get("y_m", 0.0) - before.get("y_m", 0.0)
    dtheta = wrap_angle(after.get("theta_rad", 0.0) - before.get("theta_rad", 0.0))
    if abs(dx) >= 0.005 or abs(dy) >= 0.005:
        parts.append(f"pose x {_signed(dx)} m, y {_signed(dy)} m")
    if abs(dtheta) >= 0.005:
        parts.append(f"theta {_signed(dtheta)} rad")
    if before.get("state") != after.get("state"):
        parts.append(f"state {before.get('state', '?')} -> {after.get('state')}")
    key = "nonzero_velocity_commands" if "nonzero_velocity_commands" in after \
        else "nonzero_twists_received"
    if after.get(key, 0) - before.get(key, 0) == 0:
        parts.append("no motion received")
    return "; ".join(parts)


class SimObserver:
    """Runs what the guard allowed on a simulator and reads back what it reported: the in-process
    model of a SimBackend, or ``/pupper/sim_state`` through a KarelPupper(mode="sim")'s bridge.

    Only the guard's plan is sent, through ``pipeline`` (its robot is the simulator's): a row that
    finds the robot sitting says so (a sitting robot ignores velocity, see
    :mod:`pupper_bt.kinematics`) and sends no STAND nobody planned. With ``plot_dir`` each
    :meth:`run` also draws its path to ``plot_dir/NAME.svg`` and the description ends with a
    markdown link to it (relative to ``link_base``).
    """

    def __init__(self, pipeline, *, plot_dir: Path | None = None,
                 link_base: Path | None = None) -> None:
        self.pipeline = pipeline
        self.robot = pipeline.robot
        self.plot_dir = plot_dir
        self.link_base = link_base

    def _fresh(self, reports: int) -> dict | None:
        """The simulator's state after ``reports`` more reports (or whatever came within 2 s)."""
        backend = self.robot.backend
        if backend.name == "sim":
            return {**backend.pose.to_dict(), **backend.model.counts()}
        bridge, clock = backend.bridge, self.robot.clock
        target = bridge.sim_state_count + reports
        deadline = clock.now() + _SETTLE_TIMEOUT_S
        while bridge.sim_state_count < target and clock.now() < deadline:
            clock.sleep(0.02)
        return bridge.sim_state

    def _segments(self, before: dict | None, after: dict | None) -> list[Segment] | None:
        first = int((before or {}).get("segments_total", 0))
        backend = self.robot.backend
        if backend.name == "sim":
            return backend.segments(after=first)
        if after is None or "segments" not in after:
            return None
        return [Segment.from_dict(s) for s in after["segments"] if s["index"] > first]

    def run(self, answer: Answer, *, name: str | None = None) -> str:
        """Run what the guard allowed for ``answer`` on the simulator and say what it did (and,
        given a ``name`` and a ``plot_dir``, draw it to ``NAME.svg``)."""
        self.robot.backend.connect()
        before = self._fresh(1)
        prefix = ""
        if before is not None and before.get("blocked"):  # a posture that ignores velocity (SIT)
            prefix = f"({before['blocked']} from the row before: motion is ignored until a STAND) "
        run_on(self.pipeline, answer, name=name or "evaluation")
        after = self._fresh(_SETTLE_STATES)
        segments = self._segments(before, after)
        text = prefix + describe_change(before, after, segments)
        if self.plot_dir is not None and name is not None and segments is not None:
            text += self._plot(segments, name)
        return text

    def _plot(self, segments: Sequence[Segment], name: str) -> str:
        from ..plot import plot_path

        path = self.plot_dir / f"{slug(name)}.svg"
        try:
            plot_path(segments, path, title=name)
        except PupperError as exc:  # e.g. no matplotlib: nobody asked for plots, the table stands
            log.info("evaluate: no plot for %r: %s", name, exc)
            return ""
        link = os.path.relpath(path, self.link_base) if self.link_base else str(path)
        return f" ([path]({Path(link).as_posix()}))"


def _transcriber(args: argparse.Namespace, config: CommandConfig):
    from ..speech import Transcriber  # lazy: faster-whisper is heavy

    return Transcriber(model=args.whisper_model, config=config)


def run_live_tables(cases: Sequence[Case], *, args: argparse.Namespace, llm: Parser,
                    config: CommandConfig) -> list[tuple[str, str, list[list[str]], str]]:
    """[(file stem, markdown, csv rows, title)] for the simulator and/or voice tables asked for."""
    tables = []
    robot = observer = None
    out = getattr(args, "out", None)
    plots = None if out is None or getattr(args, "no_plots", False) else Path(out) / "plots"
    try:
        if args.backend in ("sim", "ros2"):
            from ..karel import KarelPupper

            if args.backend == "sim":
                from ..backends.sim import SimBackend
                from ..clock import FakeClock

                clock = FakeClock()
                robot = KarelPupper(backend=SimBackend(clock=clock, config=config), clock=clock,
                                    config=config, echo=None)
                title = "Text commands on the in-process simulator (--backend sim)"
            else:
                robot = KarelPupper("sim", config=config, namespace=args.namespace)
                title = "Text commands on the ROS 2 simulator"
            observer = SimObserver(evaluation_pipeline(llm, config=config, robot=robot),
                                   plot_dir=plots, link_base=Path(out) if out else None)
            try:
                robot.backend.connect()
            except BackendError as exc:
                raise BackendError(f"{exc} (needed for --backend ros2)") from exc
            tables.append(("simulator_pipeline", *_sim_table(cases, llm, config, observer),
                           title))
        if args.voice:
            tables.append(("voice_pipeline", *_voice(cases, args, llm, config, observer),
                           "Voice pipeline"))
    finally:
        if robot is not None:
            robot.close()
    return tables


def _sim_table(cases, llm, config, observer) -> tuple[str, list[list[str]]]:
    header = ["Input command", "LLM output", "Validated commands", "Simulator behavior"]
    body = []
    asker = _Asker(observer.pipeline)
    for number, case in enumerate(cases, 1):
        answer = asker(case.command)
        body.append([case.command, answer.output, answer.validated_cell,
                     observer.run(answer, name=f"{number} {case.command}")])
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(c.replace("|", "\\|") for c in row) + " |" for row in body]
    return "\n".join(lines) + "\n", [header, *body]


def _voice(cases, args, llm, config, observer) -> tuple[str, list[list[str]]]:
    transcriber = _transcriber(args, config)
    with tempfile.TemporaryDirectory(prefix="pupper_bt-voice-") as tmp:
        def wav_for(case: Case) -> Path:
            if args.wav_dir is not None:
                path = Path(args.wav_dir) / f"{slug(case.command)}.wav"
                if not path.exists():
                    raise InputError(f"no recording {path} for {case.command!r}")
                return path
            return synthesize(case.command, Path(tmp) / f"{slug(case.command)}.wav",
                              voice=args.espeak_voice)

        rows: list[VoiceRow] = evaluate_voice(
            cases, llm=llm, config=config, transcribe=transcriber.transcribe, wav_for=wav_for,
            simulate=observer.run if observer is not None else None)
    markdown, table, _ = voice_table(rows)
    return markdown, table
