"""pupper_bt: say what Pupper should do; a behaviour tree does it, safely.

text or speech -> parser -> sanitize_commands() -> LanguageToTree -> py_trees tree -> backend.
"""

from __future__ import annotations

__version__ = "0.1.0"

# Every public name is imported on first access (PEP 562), so a program pays only for what it
# uses: a text command never imports speech (numpy, faster-whisper), the ROS 2 or real-robot
# backends, the language-model clients or the robot profiles.
_LAZY = {name: module for module, names in {
    "backends": ("make_backend",),
    "backends.base": ("ActionState", "Backend", "BaseBackend", "Progress"),
    "backends.mock": ("MockBackend",),
    "backends.pupper_v3": ("PupperV3Backend",),
    "backends.ros2": ("Ros2Backend",),
    "backends.sim": ("SimBackend",),
    "behaviours": ("CommandAction", "CommandOutcome", "StopFallback", "guarded"),
    "clock": ("Clock", "FakeClock", "LockstepClock", "MonotonicClock"),
    "commands": ("DEFAULT_CONFIG_PATH", "Command", "CommandConfig", "CommandSpec", "load_config"),
    "compiler": ("Compiled", "LanguageToTree", "build_tree", "clean_utterance"),
    "errors": ("BackendError", "ConfigError", "InputError", "ParserError", "PupperError",
               "TranscriptionError", "TreeFileError"),
    "executive": ("ExecutionReport", "Executive"),
    "guard": ("SafetyGuard",),
    "karel": ("KarelPupper", "execute_commands"),
    "kinematics": ("KinematicModel", "Pose", "Posture"),
    "parsers": ("MockParser", "Parser", "make_parser"),
    "parsers.auto": ("choose_parser",),
    "parsers.ollama": ("OllamaParser",),
    "parsers.openai_compat": ("OpenAICompatibleParser",),
    "prompt": ("DEFAULT_PROMPT_PATH", "load_prompt", "render_prompt"),
    "parsers.rules": ("RuleParser", "RuleResult"),
    "pipeline": ("Pipeline", "Turn"),
    "sanitize": ("Plan", "answer_items", "sanitize_commands"),
    "terminal": ("printable",),
    "confirm": ("TerminalConfirm",),
    "robot_profile": ("RobotProfile",),
    "supervise": ("NOT_INTERACTIVE", "Supervisor"),
    "hints": ("accept_flags",),
    "speech": ("Transcriber", "Transcript", "record_audio", "speech_to_text"),
    "voice": ("Listener", "ListenOptions", "AudioSource", "MicrophoneSource", "WavStreamSource",
              "StopWordSpotter"),
}.items() for name in names}


def __getattr__(name: str):
    import importlib

    if name == "evaluate":  # the report tables, a subpackage
        return importlib.import_module(".evaluate", __name__)
    if name in _LAZY:
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'pupper_bt' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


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
