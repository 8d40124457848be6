"""The lab's tables that need live parts: speech (espeak-ng + faster-whisper) and the ROS 2 simulator.

Split from evaluate.py so the text table needs neither. Speech for a case is a wav file named
after it in ``--wav-dir`` (``turn_left_and_sit.wav``) or, without one, synthesized with espeak-ng.
The simulator column says what the simulator itself reported on ``/pupper/sim_state`` before and
after the validated commands ran: pose change, state change, and whether any motion arrived.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Sequence

from .commands import CommandConfig
from .errors import BackendError, InputError
from .evaluate import Case, VoiceRow, ask, evaluate_voice, voice_table
from .parsers.base import Parser

__all__ = ["synthesize", "describe_change", "SimObserver", "run_live_tables"]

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


def describe_change(before: dict | None, after: dict | None) -> str:
    """What the simulator did between two of its state reports, in the lab table's words."""
    if after is None:
        return "(no report from the simulator: is python -m pupper_bt.sim running?)"
    before = before or {}
    parts = []
    dx = after.get("x_m", 0.0) - before.get("x_m", 0.0)
    dy = after.get("y_m", 0.0) - before.get("y_m", 0.0)
    dtheta = after.get("theta_rad", 0.0) - before.get("theta_rad", 0.0)
    if abs(dx) >= 0.005 or abs(dy) >= 0.005:
        parts.append(f"pose x {dx:+.2f} m, y {dy:+.2f} m")
    if abs(dtheta) >= 0.005:
        parts.append(f"theta {dtheta:+.2f} rad")
    heard = after.get("high_level_received", [])[len(before.get("high_level_received", [])):]
    if heard:
        parts.append("received " + ", ".join(heard))
    if before.get("state") != after.get("state"):
        parts.append(f"state {before.get('state', '?')} -> {after.get('state')}")
    moved = after.get("nonzero_twists_received", 0) - before.get("nonzero_twists_received", 0)
    if moved == 0:
        parts.append("no motion received")
    return "; ".join(parts)


class SimObserver:
    """Reads the simulator's reports through a KarelPupper(mode="sim")'s bridge."""

    def __init__(self, robot) -> None:
        self.robot = robot

    def _fresh(self, reports: int) -> dict | None:
        """The simulator's state after ``reports`` more reports (or whatever came within 2 s)."""
        bridge, clock = self.robot.backend.bridge, self.robot.clock
        target = bridge.sim_state_count + reports
        deadline = clock.now() + _SETTLE_TIMEOUT_S
        while bridge.sim_state_count < target and clock.now() < deadline:
            clock.sleep(0.02)
        return bridge.sim_state

    def run(self, commands: Sequence[str]) -> str:
        """Run validated ``commands`` on the simulator and say what it did."""
        self.robot.backend.connect()
        before = self._fresh(1)
        self.robot.run(list(commands))
        return describe_change(before, self._fresh(_SETTLE_STATES))


def _transcriber(args: argparse.Namespace, config: CommandConfig):
    from .speech import Transcriber  # lazy: faster-whisper is heavy

    return Transcriber(model=args.whisper_model, config=config)


def run_live_tables(cases: Sequence[Case], *, args: argparse.Namespace, llm: Parser,
                    config: CommandConfig) -> list[tuple[str, str, list[list[str]], str]]:
    """[(file stem, markdown, csv rows, title)] for the simulator and/or voice tables asked for."""
    tables = []
    robot = observer = None
    try:
        if args.backend == "ros2":
            from .karel import KarelPupper

            robot = KarelPupper("sim", config=config, namespace=args.namespace)
            observer = SimObserver(robot)
            try:
                robot.backend.connect()
            except BackendError as exc:
                raise BackendError(f"{exc} (needed for --backend ros2)") from exc
            tables.append(("simulator_pipeline", *_sim_table(cases, llm, config, observer),
                           "Text commands on the ROS 2 simulator"))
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
    for case in cases:
        answer = ask(llm, case.command, config=config)
        commands = answer.commands if answer.commands is not None else ("STOP",)
        raw = answer.raw.replace("\n", ", ") if answer.raw is not None else f"({answer.error})"
        body.append([case.command, raw, ", ".join(commands), observer.run(commands)])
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
