"""The exception hierarchy.

Every error the library raises on purpose is a :class:`PupperError`. Each message is one line that
says what went wrong *and what to do*, because the CLI prints it as-is. Lower-level exceptions are
translated at the boundary with ``raise ... from exc`` so the cause stays in the traceback for
developers while users see the one line.

Failures *on the robot* (a command timing out, a backend refusing an action) are not exceptions:
they are ``Status.FAILURE`` with a feedback message, reported in the ExecutionReport.
"""

from __future__ import annotations

__all__ = [
    "PupperError",
    "ConfigError",
    "InputError",
    "ParserError",
    "TranscriptionError",
    "BackendError",
    "TreeFileError",
    "HistoryError",
]


class PupperError(Exception):
    """Base class of every error pupper_bt raises on purpose."""


class ConfigError(PupperError):
    """A commands config file is missing, not JSON, or fails validation."""


class InputError(PupperError):
    """The user's input (text, audio, file) cannot be used as a command."""


class ParserError(PupperError):
    """A parser (usually a language model server) could not produce an answer."""


class TranscriptionError(InputError):
    """Audio could not be turned into text."""


class BackendError(PupperError):
    """A backend cannot be reached or set up (no simulator listening, ROS missing, ...)."""


class TreeFileError(PupperError):
    """A tree file is missing, not JSON, or not a valid tree."""


class HistoryError(PupperError):
    """The utterance log cannot be written: the robot must not move without its record."""
