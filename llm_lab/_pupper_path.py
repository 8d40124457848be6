"""Lets the lab scripts run from inside llm_lab/ in a checkout where pupper_bt is not pip-installed,
and says in one line what to install when the environment lacks a package.

This folder's commands_config.json and llm_prompt.txt are *the student's files*: the lab scripts load
them (edit them to change what the robot may do). In the repository commands_config.json is
identical to the packaged pupper_bt/commands_config.json, and llm_prompt.txt is the packaged
template (llm_prompt.template.txt here) filled from it, so the handout's own example can send it as
it is (tests keep both so); if one is deleted, the packaged file is used instead.
"""

import sys
from pathlib import Path

_ROOT = Path(__file__).resolve().parent.parent
if (_ROOT / "pupper_bt").is_dir() and str(_ROOT) not in sys.path:
    sys.path.insert(0, str(_ROOT))

LAB = Path(__file__).resolve().parent
INSTALL_HINT = "run `python -m pip install -r requirements.txt` in llm_lab/ (see llm_lab/README.md)"

try:
    import pupper_bt as _pupper_bt
    # The package imports its names on first use: touch the ones every lab script needs, so a
    # package the environment lacks (py_trees, pydantic) is this one line, not a later traceback.
    _pupper_bt.KarelPupper, _pupper_bt.load_config, _pupper_bt.SafetyGuard
except ModuleNotFoundError as _exc:
    _missing = _exc.name or str(_exc)
    print(f"error: the lab needs the Python package {_missing!r}, which this environment lacks: "
          f"{INSTALL_HINT}", file=sys.stderr)
    raise SystemExit(2) from None


def _one_line_errors(kind, value, traceback, _default=sys.excepthook):
    # The lab is used from `python3 -c "from real_llm import ..."` too: a pupper_bt error that nobody
    # caught (no server, a bad config) is its one-line message, not a traceback.
    if isinstance(value, _pupper_bt.PupperError):
        print(f"error: {value}", file=sys.stderr)
    else:
        _default(kind, value, traceback)


sys.excepthook = _one_line_errors

CONFIG_PATH = LAB / "commands_config.json"
if not CONFIG_PATH.exists():
    CONFIG_PATH = _pupper_bt.DEFAULT_CONFIG_PATH
PROMPT_PATH = LAB / "llm_prompt.txt"
if not PROMPT_PATH.exists():
    PROMPT_PATH = _pupper_bt.DEFAULT_PROMPT_PATH


def load_lab_config():
    """This folder's commands config; a bad one is one line on stderr and exit 2 (nothing runs).
    Its phrases are checked by the safety guard too (a phrase that reads as a veto is refused)."""
    try:
        config = _pupper_bt.load_config(CONFIG_PATH)
        _pupper_bt.SafetyGuard(config=config)
        return config
    except _pupper_bt.ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
