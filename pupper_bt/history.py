"""The utterance log: one JSON line per command given, whatever became of it.

Nothing is lost: refused plans, parser failures, bad audio and interrupted runs are recorded as well
as successes, so a person can always see what was said, what the parser answered and what the
robot did. Writing the log must never stop the robot from stopping: failures are logged and ignored.
"""

from __future__ import annotations

import json
import logging
import os
from pathlib import Path
from typing import Any, Mapping

from .clock import wall_time_iso

__all__ = ["default_history_path", "append_record"]

log = logging.getLogger("pupper_bt")


def default_history_path() -> Path:
    """``$PUPPER_BT_HISTORY``, else ``$XDG_STATE_HOME/pupper_bt/history.jsonl`` (~/.local/state)."""
    explicit = os.environ.get("PUPPER_BT_HISTORY")
    if explicit:
        return Path(explicit)
    state = os.environ.get("XDG_STATE_HOME") or os.path.join(os.path.expanduser("~"), ".local", "state")
    return Path(state) / "pupper_bt" / "history.jsonl"


def append_record(record: Mapping[str, Any], path: str | Path | None = None) -> Path | None:
    """Append ``record`` (plus a UTC timestamp) as one JSON line; return the path, or None on failure."""
    target = Path(path) if path is not None else default_history_path()
    line = json.dumps({"time": wall_time_iso(), **record}, ensure_ascii=False, default=str)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        with target.open("a", encoding="utf-8") as handle:
            handle.write(line + "\n")
    except OSError as exc:
        log.warning("could not write the utterance log %s: %s", target, exc)
        return None
    return target
