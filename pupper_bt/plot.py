"""A picture of where the robot went: ``--plot FILE.svg|png``.

Built from the simulator's :class:`~pupper_bt.kinematics.Segment` list, not from sampled poses:
each motion is redrawn exactly from its start pose, velocity and duration (a straight line, an
arc, or nothing for a turn on the spot), so the picture is as exact as the model and does not
depend on how often anyone looked. Drawn: the trajectory (one line per motion, SVG id
``segment-N``), the start pose (``start-pose``) and end pose (``end-pose``) as arrows, and each
command labelled ``N LABEL`` at its segment (postures and ignored motions at the point they
happened). matplotlib (``pip install 'pupper_bt[plot]'``) is imported only here, on the Agg
backend, so nothing else pays for it.

:class:`PathRecorder` collects one run's segments from a backend: the in-process model of
``--backend sim``, or the ROS 2 simulator's reports on ``/pupper/sim_state`` for ``--backend
ros2`` (a real robot sends none: then there is nothing to draw, and it says so).
"""

from __future__ import annotations

import importlib.util
import logging
import math
from pathlib import Path
from typing import Any, Sequence

from .errors import BackendError, InputError
from .hints import flag_hint
from .kinematics import Segment

__all__ = ["plot_path", "path_points", "check_plot", "PathRecorder", "PLOT_SUFFIXES"]

log = logging.getLogger("pupper_bt")

PLOT_SUFFIXES = (".svg", ".png")
_SETTLE_REPORTS = 2        # simulator reports to wait for after a run (10 Hz by default)
_SETTLE_TIMEOUT_S = 2.0


def _no_report() -> str:
    plot = flag_hint("--plot", "--plot", "the path plot")
    return (f"{plot} has nothing to draw from: no simulator report on /pupper/sim_state within 2 s "
            f"(a real robot sends none; {flag_hint('--plot', 'drop --plot, or ')}run "
            "`python -m pupper_bt.sim`)")


def _needs_sim(backend: str) -> str:
    return (f"{flag_hint('--plot', '--plot', 'a path plot')} needs "
            f"{flag_hint('--backend', '--backend sim or ros2', 'the sim or ros2 backend')} "
            f"(the {backend} backend has no path)")


def path_points(segment: Segment, *, step_rad: float = 0.05,
                step_m: float = 0.02) -> list[tuple[float, float]]:
    """The (x, y) points of one motion, from its start pose and velocity (exact unicycle)."""
    x0, y0, th0 = segment.start
    duration = segment.duration_s or 0.0
    v, w = segment.linear_x_mps, segment.angular_z_radps
    if segment.kind != "motion" or duration <= 0 or v == 0.0:
        return [(x0, y0), (segment.end[0], segment.end[1])]
    n = max(1, math.ceil(max(abs(w) * duration / step_rad, abs(v) * duration / step_m)))
    n = min(n, 2000)
    points = []
    for i in range(n + 1):
        t = duration * i / n
        if abs(w) < 1e-9:
            points.append((x0 + v * math.cos(th0) * t, y0 + v * math.sin(th0) * t))
        else:
            th = th0 + w * t
            points.append((x0 + v / w * (math.sin(th) - math.sin(th0)),
                           y0 - v / w * (math.cos(th) - math.cos(th0))))
    points[-1] = (segment.end[0], segment.end[1])  # the model's own end, to the last bit
    return points


def check_plot(path: str | Path, *, backend: str) -> None:
    """InputError unless a path can be drawn to ``path`` for ``backend`` (checked before a run)."""
    if Path(path).suffix.lower() not in PLOT_SUFFIXES:
        raise InputError(f"cannot plot to {Path(path).name}: use a .svg or .png file name")
    if backend not in ("sim", "ros2"):
        raise InputError(_needs_sim(backend))
    if importlib.util.find_spec("matplotlib") is None:
        raise InputError("a path plot needs matplotlib: pip install 'pupper_bt[plot]'")


def _pyplot() -> Any:
    try:
        import matplotlib
    except ImportError as exc:
        raise InputError("a path plot needs matplotlib: pip install 'pupper_bt[plot]'") from exc
    matplotlib.use("Agg", force=True)
    matplotlib.rcParams["svg.fonttype"] = "none"  # labels stay text in the SVG
    matplotlib.rcParams["svg.hashsalt"] = "pupper_bt"  # the same run draws the same file
    import matplotlib.pyplot as plt

    return plt


def plot_path(segments: Sequence[Segment], path: str | Path, *, title: str | None = None,
              start: tuple[float, float, float] | None = None) -> Path:
    """Draw ``segments`` to ``path`` (.svg or .png); return the path written.

    ``start`` is the pose to mark as the start when ``segments`` is empty (default: the first
    segment's start, or the origin).
    """
    path = Path(path)
    if path.suffix.lower() not in PLOT_SUFFIXES:
        raise InputError(f"cannot plot to {path.name}: use a .svg or .png file name")
    plt = _pyplot()
    segments = list(segments)
    first = segments[0].start if segments else (start or (0.0, 0.0, 0.0))
    last = segments[-1].end if segments else first
    fig, ax = plt.subplots(figsize=(6, 6))
    try:
        xs, ys = [first[0], last[0]], [first[1], last[1]]
        motions = 0
        for seg in segments:
            if seg.kind == "motion":
                pts = path_points(seg)
                px, py = [p[0] for p in pts], [p[1] for p in pts]
                (line,) = ax.plot(px, py, "-", color=f"C{motions % 10}", linewidth=2)
                line.set_gid(f"segment-{seg.index}")
                xs += px
                ys += py
                motions += 1
                mid = pts[len(pts) // 2]
                text = f"{seg.index} {seg.label}"
            else:
                mid = (seg.start[0], seg.start[1])
                text = f"{seg.index} {seg.label}" + (f" (ignored: {seg.reason})" if seg.reason else "")
            ax.annotate(text, mid, xytext=(6, 6 + 10 * (seg.index % 3)),
                        textcoords="offset points", fontsize=8, gid=f"label-{seg.index}")
        span = max(max(xs) - min(xs), max(ys) - min(ys), 0.2)
        for pose, gid, colour, name in ((first, "start-pose", "green", "start"),
                                        (last, "end-pose", "red", "end")):
            length = 0.12 * span
            arrow = ax.arrow(pose[0], pose[1], length * math.cos(pose[2]),
                             length * math.sin(pose[2]), width=0.01 * span,
                             length_includes_head=True, color=colour, alpha=0.8, label=name)
            arrow.set_gid(gid)
            xs.append(pose[0] + length * math.cos(pose[2]))
            ys.append(pose[1] + length * math.sin(pose[2]))
        pad = 0.15 * span
        ax.set_xlim(min(xs) - pad, max(xs) + pad)
        ax.set_ylim(min(ys) - pad, max(ys) + pad)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x (m, forward at start)")
        ax.set_ylabel("y (m, left at start)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
        ignored = sum(1 for seg in segments if seg.kind == "ignored")
        ax.set_title(title or f"Pupper path: {motions} motion(s)"
                              + (f", {ignored} ignored" if ignored else "")
                              + f"; end x={last[0]:.2f} y={last[1]:.2f} theta={last[2]:.2f}",
                     fontsize=9)
        path.parent.mkdir(parents=True, exist_ok=True)
        try:
            fig.savefig(path, format=path.suffix.lower()[1:], bbox_inches="tight", metadata={"Date": None}
                        if path.suffix.lower() == ".svg" else None)
        except OSError as exc:
            raise InputError(f"cannot write the plot {path}: {exc.strerror or exc}") from exc
    finally:
        plt.close(fig)
    log.info("plot: %d segment(s) drawn to %s", len(segments), path)
    return path


class PathRecorder:
    """One run's segments from a sim or ros2 backend: :meth:`begin` before, :meth:`segments` after.

    Only reads what the simulator reports; nothing here decides anything about the robot.
    """

    def __init__(self, backend: Any, *, clock: Any) -> None:
        self._backend = backend
        self._clock = clock
        self._after = 0

    def _model(self):
        return self._backend.model if self._backend.name == "sim" else None

    def _bridge(self):
        return getattr(self._backend, "bridge", None) if self._backend.name == "ros2" else None

    def _fresh_state(self, reports: int) -> dict | None:
        bridge = self._bridge()
        target = bridge.sim_state_count + reports
        deadline = self._clock.now() + _SETTLE_TIMEOUT_S
        while bridge.sim_state_count < target and self._clock.now() < deadline:
            self._clock.sleep(0.02)
        return bridge.sim_state

    def begin(self) -> None:
        """Note where the run starts (connects a ros2 backend, which the run would do anyway)."""
        model = self._model()
        if model is not None:
            self._after = model.counts()["segments_total"]
            return
        if self._bridge() is None:
            raise InputError(_needs_sim(self._backend.name))
        self._backend.connect()
        state = self._fresh_state(1)
        if not state or "segments_total" not in state:  # a real robot: say so before it moves
            raise BackendError(_no_report())
        self._after = int(state["segments_total"])

    def segments(self) -> list[Segment]:
        """The segments of the run since :meth:`begin`."""
        if self._model() is not None:
            return self._backend.segments(after=self._after)
        state = self._fresh_state(_SETTLE_REPORTS)
        if not state or "segments" not in state:
            raise BackendError(_no_report())
        found = [Segment.from_dict(s) for s in state["segments"] if s["index"] > self._after]
        if found and found[0].index > self._after + 1:
            log.warning("plot: the simulator reports its last %d commands; the first %d of this "
                        "run are not drawn", len(state["segments"]),
                        found[0].index - self._after - 1)
        return found
