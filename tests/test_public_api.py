"""The public API is explicit and pinned: changing it is a decision, not an accident."""

from __future__ import annotations

import ast
from pathlib import Path

import pupper_bt

PACKAGE = Path(pupper_bt.__file__).resolve().parent

EXPECTED = {
    "ActionState", "Backend", "BackendError", "BaseBackend", "Clock", "Command", "CommandAction",
    "CommandConfig", "CommandOutcome", "CommandSpec", "Compiled", "ConfigError", "ExecutionReport",
    "Executive", "FakeClock", "InputError", "KarelPupper", "KinematicModel", "LanguageToTree", "MockBackend", "MockParser",
    "MonotonicClock", "OllamaParser", "OpenAICompatibleParser", "Parser", "ParserError", "Pipeline", "Plan", "Pose", "Posture", "Progress", "PupperError", "Ros2Backend", "RuleParser", "RuleResult", "SafetyGuard", "SimBackend",
    "StopFallback", "TerminalConfirm", "Transcriber", "Transcript", "TranscriptionError", "TreeFileError", "Turn", "build_tree", "choose_parser", "clean_utterance", "evaluate", "accept_flags", "execute_commands", "guarded",
    "load_config", "load_prompt", "make_backend", "make_parser", "printable", "record_audio", "sanitize_commands", "speech_to_text", "__version__",
    # labconfig: the config as the one source of the command set
    "answer_items", "render_prompt", "DEFAULT_CONFIG_PATH", "DEFAULT_PROMPT_PATH",
    # live voice (issue 12)
    "AudioSource", "ListenOptions", "Listener", "LockstepClock", "MicrophoneSource", "StopWordSpotter",
    "WavStreamSource",
    # the real Pupper v3 (issue 17)
    "NOT_INTERACTIVE", "PupperV3Backend", "RobotProfile", "Supervisor",
}


def test_all_is_pinned():
    assert set(pupper_bt.__all__) == EXPECTED
    assert len(pupper_bt.__all__) == len(set(pupper_bt.__all__))


def test_every_name_resolves():
    for name in pupper_bt.__all__:
        assert getattr(pupper_bt, name) is not None, name


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


def test_time_is_read_only_in_the_clock_module():
    offenders = [p.relative_to(PACKAGE) for p in PACKAGE.rglob("*.py")
                 if p.name != "clock.py" and "time" in _imports(p)]
    assert offenders == [], "use an injected Clock (pupper_bt.clock), not the time module"


def test_behaviours_and_core_never_import_rclpy_or_whisper_at_module_level():
    for name in ("behaviours.py", "compiler.py", "executive.py", "sanitize.py", "commands.py", "run.py"):
        tree = ast.parse((PACKAGE / name).read_text(encoding="utf-8"))
        top_level = {alias.name.split(".")[0] for node in tree.body if isinstance(node, ast.Import)
                     for alias in node.names}
        top_level |= {node.module.split(".")[0] for node in tree.body
                      if isinstance(node, ast.ImportFrom) and node.module and node.level == 0}
        assert not top_level & {"rclpy", "faster_whisper", "sounddevice", "llama_cpp"}, name


def test_library_never_prints():
    # Front ends print; confirm.py and supervise.py (the real robot's) are the prompts a front end
    # shows a person at its terminal.
    allowed = {"run.py", "__main__.py", "mock.py", "evaluate.py", "sim.py", "launch.py",
               "confirm.py", "supervise.py", "topic.py"}
    for path in PACKAGE.rglob("*.py"):
        if path.name in allowed:
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call)
                 and isinstance(n.func, ast.Name) and n.func.id == "print"]
        assert not calls, f"{path.relative_to(PACKAGE)} prints; log to logging.getLogger('pupper_bt')"
