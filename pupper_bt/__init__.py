"""pupper_bt: say what Pupper should do; a behaviour tree does it, safely.

text or speech -> parser -> sanitize_commands() -> LanguageToTree -> py_trees tree -> backend.
"""

from __future__ import annotations

from .backends.base import ActionState, Backend, BaseBackend, Progress
from .backends.mock import MockBackend
from .behaviours import CommandAction, CommandOutcome, StopFallback, guarded
from .clock import Clock, FakeClock, MonotonicClock
from .commands import Command, CommandConfig, CommandSpec, load_config
from .compiler import Compiled, LanguageToTree, build_tree, clean_utterance
from .errors import (
    BackendError,
    ConfigError,
    InputError,
    ParserError,
    PupperError,
    TranscriptionError,
    TreeFileError,
)
from .executive import ExecutionReport, Executive
from . import evaluate
from .karel import KarelPupper, execute_commands
from .parsers import MockParser, Parser, make_parser
from .parsers.rules import RuleParser, RuleResult
from .pipeline import Pipeline, Turn
from .sanitize import Plan, sanitize_commands

__version__ = "0.1.0"

__all__ = [
    "ActionState",
    "Backend",
    "BackendError",
    "BaseBackend",
    "Clock",
    "Command",
    "CommandAction",
    "CommandConfig",
    "CommandOutcome",
    "CommandSpec",
    "Compiled",
    "ConfigError",
    "ExecutionReport",
    "Executive",
    "FakeClock",
    "InputError",
    "KarelPupper",
    "LanguageToTree",
    "MockBackend",
    "MockParser",
    "MonotonicClock",
    "Parser",
    "ParserError",
    "Pipeline",
    "Plan",
    "Progress",
    "PupperError",
    "RuleParser",
    "RuleResult",
    "StopFallback",
    "TranscriptionError",
    "TreeFileError",
    "Turn",
    "build_tree",
    "clean_utterance",
    "evaluate",
    "execute_commands",
    "guarded",
    "load_config",
    "make_parser",
    "sanitize_commands",
    "__version__",
]
