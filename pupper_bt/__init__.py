"""pupper_bt: say what Pupper should do; a behaviour tree does it, safely.

text or speech -> parser -> sanitize_commands() -> LanguageToTree -> py_trees tree -> backend.
"""

from __future__ import annotations

# Before the imports: the start-up cache (pupper_bt.cache) keys on it while they run.
__version__ = "0.1.0"

from .backends import make_backend
from .backends.base import ActionState, Backend, BaseBackend, Progress
from .backends.mock import MockBackend
from .backends.pupper_v3 import PupperV3Backend
from .backends.ros2 import Ros2Backend
from .backends.sim import SimBackend
from .behaviours import CommandAction, CommandOutcome, StopFallback, guarded
from .clock import Clock, FakeClock, LockstepClock, MonotonicClock
from .commands import DEFAULT_CONFIG_PATH, Command, CommandConfig, CommandSpec, load_config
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
from .guard import SafetyGuard
from .karel import KarelPupper, execute_commands
from .kinematics import KinematicModel, Pose, Posture
from .parsers import MockParser, Parser, make_parser
from .parsers.auto import choose_parser
from .parsers.ollama import OllamaParser
from .parsers.openai_compat import OpenAICompatibleParser
from .prompt import DEFAULT_PROMPT_PATH, load_prompt, render_prompt
from .parsers.rules import RuleParser, RuleResult
from .pipeline import Pipeline, Turn
from .sanitize import Plan, answer_items, sanitize_commands
from .terminal import printable
from .confirm import TerminalConfirm
from .robot_profile import RobotProfile
from .supervise import NOT_INTERACTIVE, Supervisor
from .hints import accept_flags


# Speech pulls in numpy (and, on first use, faster-whisper): imported on first access, so a
# text command never pays for it (PEP 562).
_LAZY = {"Transcriber": "speech", "Transcript": "speech", "record_audio": "speech",
         "speech_to_text": "speech", "Listener": "voice", "ListenOptions": "voice",
         "AudioSource": "voice", "MicrophoneSource": "voice", "WavStreamSource": "voice",
         "StopWordSpotter": "voice"}


def __getattr__(name: str):
    if name == "evaluate":
        # The report tables, imported on first use: a text command never pays for them.
        import importlib

        return importlib.import_module(".evaluate", __name__)
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'pupper_bt' has no attribute {name!r}")

__all__ = [
    "ActionState",
    "AudioSource",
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
    "DEFAULT_CONFIG_PATH",
    "DEFAULT_PROMPT_PATH",
    "ExecutionReport",
    "Executive",
    "FakeClock",
    "InputError",
    "KarelPupper",
    "KinematicModel",
    "ListenOptions",
    "Listener",
    "LockstepClock",
    "MicrophoneSource",
    "LanguageToTree",
    "MockBackend",
    "MockParser",
    "MonotonicClock",
    "OllamaParser",
    "OpenAICompatibleParser",
    "Parser",
    "ParserError",
    "Pipeline",
    "Plan",
    "Pose",
    "Posture",
    "Progress",
    "PupperError",
    "NOT_INTERACTIVE",
    "PupperV3Backend",
    "RobotProfile",
    "Ros2Backend",
    "Supervisor",
    "RuleParser",
    "RuleResult",
    "SafetyGuard",
    "SimBackend",
    "StopFallback",
    "TerminalConfirm",
    "StopWordSpotter",
    "Transcriber",
    "Transcript",
    "TranscriptionError",
    "TreeFileError",
    "Turn",
    "accept_flags",
    "answer_items",
    "WavStreamSource",
    "build_tree",
    "choose_parser",
    "clean_utterance",
    "evaluate",
    "make_backend",
    "printable",
    "execute_commands",
    "guarded",
    "load_config",
    "load_prompt",
    "make_parser",
    "record_audio",
    "render_prompt",
    "sanitize_commands",
    "speech_to_text",
    "__version__",
]
