"""The utterance log: one JSON line per command given, whatever became of it, written *ahead*.

Nothing is lost: refused plans, parser failures, bad audio and interrupted runs are recorded as well
as successes, so a person can always see what was said, what the parser answered and what the
robot did.

Write-ahead: before the robot moves, :class:`~pupper_bt.pipeline.Pipeline` appends the turn with
``status: "STARTED"``, its plan and a unique ``id``; when the run ends it appends the outcome under
the same ``id``. A process killed mid-plan (SIGKILL, power cut of the laptop) therefore leaves the
STARTED line behind. If that first line cannot be written, the robot does not move
(:class:`~pupper_bt.errors.HistoryError`): a robot that moves without a record is what the log
exists to prevent. A failure to write the *outcome* only logs a warning, because by then the robot
must still be stopped.

Each record is one ``os.write`` on a file opened with O_APPEND, so a signal handler (which Python
runs between bytecodes) can never leave half a line, and concurrent writers never interleave. Only
regular files are accepted: a directory, FIFO, socket or device (``/dev/full``) is refused.
:func:`read_history` folds the log back to one record per utterance.
"""

from __future__ import annotations

import json
import logging
import os
import stat
from pathlib import Path
from typing import Any, Mapping

from .clock import wall_time_iso
from .errors import HistoryError
from .hints import flag_hint

__all__ = ["default_history_path", "append_record", "check_history", "new_record_id", "read_history",
           "fold_records", "utterance_record"]

log = logging.getLogger("pupper_bt")

def _fix() -> str:
    """What to do about a log that cannot be kept, in the running program's words."""
    return (flag_hint("--history", "point --history (or $PUPPER_BT_HISTORY)", "point $PUPPER_BT_HISTORY")
            + " at a writable file" + flag_hint("--no-history", ", or pass --no-history"))


def default_history_path() -> Path:
    """``$PUPPER_BT_HISTORY``, else ``$XDG_STATE_HOME/pupper_bt/history.jsonl`` (~/.local/state)."""
    explicit = os.environ.get("PUPPER_BT_HISTORY")
    if explicit:
        return Path(explicit)
    state = os.environ.get("XDG_STATE_HOME") or os.path.join(os.path.expanduser("~"), ".local", "state")
    return Path(state) / "pupper_bt" / "history.jsonl"


def utterance_record(
    *,
    input: str,
    text: str | None,
    status: str | None,
    transcript: Any = None,
    parser: str | None = None,
    raw: str | None = None,
    commands: Any = (),
    rejected: Any = (),
    reason: str | None = None,
    events: Any = (),
    outcomes: Any = (),
    error: str | None = None,
    **extra: Any,
) -> dict:
    """One utterance's record, laid out here only: every writer (the pipeline's turns, the CLI's
    early failures, the listener's ignored speech) builds it with this, so the log's readers
    (the console's history, ``--json``) can rely on its keys. ``transcript`` is a Transcript (or
    anything with ``to_dict()``), a dict, or None; ``extra`` keys follow the standard ones."""
    if transcript is not None and not isinstance(transcript, dict):
        to_dict = getattr(transcript, "to_dict", None)
        t = transcript
        transcript = to_dict() if callable(to_dict) else {
            "text": t.text, "confidence": round(t.confidence, 3), "language": t.language,
            "duration_s": round(t.duration_s, 3)}
    return {
        "input": input, "text": text, "transcript": transcript, "parser": parser, "raw": raw,
        "commands": list(commands), "rejected": list(rejected), "reason": reason,
        "status": status, "events": list(events), "outcomes": list(outcomes), "error": error,
        **extra,
    }


def new_record_id() -> str:
    """A unique id joining an utterance's STARTED record to its outcome (128 random bits, hex;
    the uuid module is not imported for it: the CLI's cold start pays for every import)."""
    return os.urandom(16).hex()


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO"),
                       (stat.S_ISSOCK, "a socket"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device")):
        if test(mode):
            return name
    return "not a regular file"


def _open_append(target: Path) -> tuple[int, bool]:
    """(fd open for appending, whether the file lacks its final newline); HistoryError if unusable."""
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        if target.exists() and not target.is_file():  # also catches a FIFO before open() blocks
            raise HistoryError(
                f"utterance log {target} is {_kind(target.stat().st_mode)}, not a file: {_fix()}")
        flags = os.O_WRONLY | os.O_APPEND | os.O_CREAT | getattr(os, "O_NONBLOCK", 0)
        flags |= getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOCTTY", 0)
        fd = os.open(target, flags, 0o644)
    except HistoryError:
        raise
    except (OSError, ValueError) as exc:
        raise HistoryError(f"cannot write the utterance log {target}: "
                           f"{exc.strerror if isinstance(exc, OSError) and exc.strerror else exc}; {_fix()}") from exc
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):  # swapped for a FIFO or device since the check
            raise HistoryError(f"utterance log {target} is {_kind(info.st_mode)}, not a file: {_fix()}")
        missing_newline = False
        if info.st_size > 0:
            with open(target, "rb") as reader:
                reader.seek(-1, os.SEEK_END)
                missing_newline = reader.read(1) != b"\n"
    except BaseException:
        os.close(fd)
        raise
    return fd, missing_newline


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        written = os.write(fd, view)
        view = view[written:]


def check_history(path: str | Path | None = None) -> Path:
    """The log's path if a record can be appended to it now; HistoryError (one line) if not.

    Opens the file as :func:`append_record` does; writes nothing (except a missing final newline).
    """
    target = Path(path) if path is not None else default_history_path()
    fd, missing_newline = _open_append(target)
    try:
        if missing_newline:
            _write_all(fd, b"\n")
    except OSError as exc:
        raise HistoryError(f"cannot write the utterance log {target}: {exc.strerror}; {_fix()}") from exc
    finally:
        os.close(fd)
    return target


def append_record(
    record: Mapping[str, Any], path: str | Path | None = None, *, strict: bool = False
) -> Path | None:
    """Append ``record`` (plus a UTC timestamp) as one JSON line; return the path.

    On failure: with ``strict`` raise HistoryError (the write-ahead record: nothing may move
    without it), else log a warning and return None (an outcome must never stop the robot from
    stopping). Text that is not valid Unicode (undecodable bytes in argv arrive as lone
    surrogates) is written as JSON ``\\udcXX`` escapes, so the line stays valid UTF-8 and JSON.
    """
    target = Path(path) if path is not None else default_history_path()
    line = json.dumps({"time": wall_time_iso(), **record}, ensure_ascii=False, default=str)
    # Lone surrogates occur only inside JSON strings, where "\udcff" is a valid JSON escape.
    data = (line + "\n").encode("utf-8", errors="backslashreplace")
    try:
        fd, missing_newline = _open_append(target)
        try:
            _write_all(fd, (b"\n" if missing_newline else b"") + data)
        except OSError as exc:
            raise HistoryError(f"cannot write the utterance log {target}: {exc.strerror}; {_fix()}") from exc
        finally:
            os.close(fd)
    except HistoryError as exc:
        if strict:
            raise
        log.warning("%s", exc)
        return None
    return target


def read_history(path: str | Path | None = None) -> list[dict]:
    """One record per utterance, oldest first: the outcome where there is one, else the STARTED
    record (the process died mid-plan). Lines that are not JSON objects are skipped."""
    target = Path(path) if path is not None else default_history_path()
    return fold_records(target.read_text(encoding="utf-8", errors="replace"))


def fold_records(text: str) -> list[dict]:
    """The log's lines as one record per utterance: a STARTED line and its outcome (same ``id``)
    become one, the outcome's keys winning. Lines that are not JSON objects are skipped."""
    records: dict[Any, dict] = {}
    for number, line in enumerate(text.splitlines()):
        try:
            record = json.loads(line)
        except ValueError:
            continue  # another writer's half line: skipped, never fatal
        if isinstance(record, dict):
            key = record.get("id") or f"line {number}"
            records[key] = {**records.get(key, {}), **record}
    return list(records.values())
