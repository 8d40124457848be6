"""animation_controller_py as the robot runs it (ros2_ws/src/animation_controller_py).

Every ``*.csv`` in the animations directory is one animation named by the file's stem: a header
naming the 12 joints (other columns, such as timestamps, are ignored; ``#`` lines are comments)
and one keyframe per row. Selecting a known name switches the controllers (BEST_EFFORT: the
three forward command controllers on, both neural controllers off), blends from the current joint
positions to the first keyframe over ``init_duration_s``, then plays the keyframes at
``frame_rate_hz`` and stops when the last one has played: ``init + frames / rate`` seconds in all.
Nothing is published when it ends (no completion signal); the forward controllers stay active and
hold the last keyframe. An unknown name is logged ("Animation 'x' not found") and ignored.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

from ..errors import ConfigError

__all__ = ["Animation", "AnimationPlayer", "load_animations"]


@dataclass(frozen=True)
class Animation:
    name: str
    keyframes: tuple[tuple[float, ...], ...]  # rows in the profile's joint order

    @property
    def frames(self) -> int:
        return len(self.keyframes)


def _read_csv(path: Path, joints: tuple[str, ...]) -> Animation:
    with path.open(newline="", encoding="utf-8") as handle:
        rows = csv.reader(line for line in handle if line.strip() and not line.startswith("#"))
        header = next(rows, None)
        if header is None:
            raise ConfigError(f"animation {path} is empty: it needs a header naming the joints")
        missing = [j for j in joints if j not in header]
        if missing:
            raise ConfigError(f"animation {path} has no column for {', '.join(missing)}")
        columns = [header.index(j) for j in joints]
        try:
            keyframes = tuple(tuple(float(row[c]) for c in columns) for row in rows)
        except (ValueError, IndexError) as exc:
            raise ConfigError(f"animation {path} has a row that is not {len(joints)} numbers "
                              f"({exc})") from exc
    if not keyframes:
        raise ConfigError(f"animation {path} has no keyframes")
    return Animation(name=path.stem, keyframes=keyframes)


def load_animations(directory: Path, joints: tuple[str, ...]) -> dict[str, Animation]:
    """Every CSV in ``directory`` by stem; ConfigError if there is none or one is unreadable."""
    paths = sorted(Path(directory).glob("*.csv"))
    if not paths:
        raise ConfigError(f"no animation CSV files in {directory}: check --animations")
    return {path.stem: _read_csv(path, joints) for path in paths}


class AnimationPlayer:
    """Which animation plays and where it is; the caller switches the controllers."""

    def __init__(self, *, animations: dict[str, Animation], frame_rate_hz: float,
                 init_duration_s: float) -> None:
        self.animations = animations
        self.frame_rate_hz = frame_rate_hz
        self.init_duration_s = init_duration_s
        self.current: Animation | None = None
        self.started_s: float | None = None
        self._start_positions: tuple[float, ...] = ()
        self._playing_logged = False

    def duration_s(self, name: str) -> float:
        return self.init_duration_s + self.animations[name].frames / self.frame_rate_hz

    def select(self, name: str, *, now_s: float, positions: tuple[float, ...]) -> bool:
        """Start ``name`` from ``positions`` (the joints now); False (ignored) if unknown."""
        animation = self.animations.get(name)
        if animation is None:
            return False
        self.current = animation
        self.started_s = now_s
        self._start_positions = positions
        self._playing_logged = False
        return True

    def phase(self, now_s: float) -> str | None:
        """None (nothing selected or finished), "blend" or "playing"."""
        if self.current is None or self.started_s is None:
            return None
        since = now_s - self.started_s
        if since < self.init_duration_s:
            return "blend"
        if (since - self.init_duration_s) * self.frame_rate_hz >= self.current.frames:
            return None
        return "playing"

    def tick(self, now_s: float) -> list[str]:
        """Advance; the robot's log lines for playback starting and the animation completing."""
        if self.current is None:
            return []
        phase = self.phase(now_s)
        events = []
        if phase in ("playing", None) and not self._playing_logged:
            self._playing_logged = True
            events.append(f"Starting animation playback: {self.current.name}")
        if phase is None:
            events.append(f"Animation '{self.current.name}' completed")
            self.current = None
        return events

    def positions(self, now_s: float) -> tuple[float, ...] | None:
        """The commanded joint positions now, or None with no animation selected."""
        animation = self.current
        if animation is None or self.started_s is None:
            return None
        since = now_s - self.started_s
        first = animation.keyframes[0]
        if since < self.init_duration_s:
            alpha = since / self.init_duration_s
            return tuple(a * (1.0 - alpha) + b * alpha
                         for a, b in zip(self._start_positions, first))
        exact = (since - self.init_duration_s) * self.frame_rate_hz
        index = min(int(exact), animation.frames - 1)
        following = animation.keyframes[min(index + 1, animation.frames - 1)]
        alpha = min(max(exact - index, 0.0), 1.0)
        return tuple(a * (1.0 - alpha) + b * alpha
                     for a, b in zip(animation.keyframes[index], following))
