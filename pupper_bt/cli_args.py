"""The command line's arguments: what ``python -m pupper_bt.run`` accepts, declared once.

Kept apart from run.py so the flags (which tests/test_hints.py checks every hint against) are one
small module, and run.py stays the program that uses them.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from .backends import BACKENDS
from .errors import InputError
from .parsers import PARSERS
from .treefile import example_trees

__all__ = ["build_arg_parser", "llm_timeout", "LLM_TIMEOUT_ENV"]

LLM_TIMEOUT_ENV = "PUPPER_LLM_TIMEOUT"


def _prog_name() -> str:
    """``pupper-bt`` when run as the console script, ``python -m pupper_bt.run`` otherwise."""
    name = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else ""
    if not name or name in ("__main__.py", "run.py", "-c") or name.endswith(".py"):
        return "python -m pupper_bt.run"
    return name


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds") from None
    if not 0 < value <= 600:  # also false for NaN
        raise argparse.ArgumentTypeError(f"{text!r}: give 0 < seconds <= 600")
    return value


def build_arg_parser() -> argparse.ArgumentParser:
    prog = _prog_name()
    p = argparse.ArgumentParser(
        prog=prog,
        description="Tell Pupper what to do. Only validated commands ever reach the robot.",
        epilog=f'example: {prog} --text "turn left and sit"',
    )
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument("--text", metavar="TEXT", help='what to do, e.g. "turn left and sit" ("-" reads stdin)')
    source.add_argument("--audio", metavar="FILE.wav", type=Path, help="a recorded spoken command")
    source.add_argument("--record", metavar="SECONDS", type=float, help="record from the microphone (3-5 s)")
    source.add_argument("--tree", metavar="FILE.json|NAME", type=Path,
                        help="run a tree file, e.g. trees/greeting.json, or a packaged example by name: "
                             + ", ".join(example_trees()))
    source.add_argument("--listen", action="store_true",
                        help='listen continuously and act when speech ends; say "stop" to interrupt (see --audio-stream)')
    source.add_argument("--emergency-stop", action="store_true",
                        help="with --backend pupper-v3: publish /emergency_stop (the robot is damped "
                             "until a person re-activates it with the joystick) and exit")
    p.add_argument("--parser", choices=PARSERS, default="auto",
                   help="auto (default): the offline rule parser; only a request it cannot verify "
                        "goes to Ollama at OLLAMA_URL, if reachable")
    p.add_argument("--allow-unverified", action="store_true",
                   help="run a language model's plan for a request the grammar could not verify "
                        "without asking (the safety veto and limits still apply; the rules' own "
                        "partial reading is always asked about)")
    p.add_argument("--backend", choices=BACKENDS, default="mock", help="mock (default) prints; sim simulates; ros2 drives the ROS 2 simulator; "
                        "pupper-v3 drives a real Pupper v3 (every plan is confirmed by a person)")
    p.add_argument("--dry-run", action="store_true", help="compile and show the tree; execute nothing")
    p.add_argument("--render", metavar="PATH", type=Path, help="draw the tree to PATH (.dot; .svg/.png need Graphviz)")
    p.add_argument("--plot", metavar="FILE", type=Path,
                   help="draw the robot's path to FILE.svg|png (--backend sim or ros2; pip install 'pupper_bt[plot]')")
    p.add_argument("--config", metavar="FILE", type=Path, help="a commands_config.json to use instead of the packaged one")
    p.add_argument("--json", action="store_true", help="print exactly one JSON object on stdout")
    p.add_argument("--realtime", action="store_true",
                   help="pace mock/sim runs on the wall clock (they run in simulated time by default)")
    llm = p.add_argument_group("language model options")
    llm.add_argument("--prompt", metavar="FILE", type=Path, dest="prompt_path", help="a prompt file instead of the packaged llm_prompt.txt")
    llm.add_argument("--model", help="model name (default: $OLLAMA_MODEL or $OPENAI_MODEL)")
    llm.add_argument("--llm-url", dest="url", help="server URL (default: $OLLAMA_URL or $OPENAI_BASE_URL)")
    llm.add_argument("--api-key", help="API key for an OpenAI-compatible server (default: $OPENAI_API_KEY)")
    llm.add_argument("--llm-timeout", metavar="S", type=_seconds,
                     help=f"give up on the model after S seconds in all (default: ${LLM_TIMEOUT_ENV} or 30)")
    voice = p.add_argument_group("voice options")
    voice.add_argument("--whisper-model", metavar="PATH_OR_NAME", help="faster-whisper model (default: $PUPPER_WHISPER_MODEL or bundled tiny.en)")
    from .voice.cli import add_arguments as _listen_arguments  # light: heavy imports are inside listen()

    _listen_arguments(p, p.add_argument_group("listening options"))
    ros = p.add_argument_group("ROS 2 options")
    ros.add_argument("--namespace", default="", help="ROS 2 namespace of the robot to address, e.g. pupper2")
    p.add_argument("--history", metavar="FILE", type=Path, help="utterance log (default: $PUPPER_BT_HISTORY or ~/.local/state/pupper_bt/history.jsonl)")
    p.add_argument("--no-history", action="store_true", help="do not append to the utterance log")
    p.add_argument("-q", "--quiet", action="store_true", help="print only what the robot does")
    p.add_argument("-v", "--verbose", action="count", default=0, help="log more (-vv for debug)")
    return p


def llm_timeout(args: argparse.Namespace) -> float | None:
    """--llm-timeout, else $PUPPER_LLM_TIMEOUT (checked here, so a typo is a usage error)."""
    if args.llm_timeout is not None:
        return args.llm_timeout
    value = os.environ.get(LLM_TIMEOUT_ENV)
    if not value:
        return None
    try:
        return _seconds(value)
    except argparse.ArgumentTypeError as exc:
        raise InputError(f"{LLM_TIMEOUT_ENV}={exc}: set it to a number of seconds, e.g. 30") from None


