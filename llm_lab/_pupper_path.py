"""Lets the lab scripts run from inside llm_lab/ in a checkout where pupper_bt is not pip-installed."""

import sys
from pathlib import Path

_ROOT = Path(__file__).resolve().parent.parent
if (_ROOT / "pupper_bt").is_dir() and str(_ROOT) not in sys.path:
    sys.path.insert(0, str(_ROOT))

LAB = Path(__file__).resolve().parent
CONFIG_PATH = LAB / "commands_config.json"
PROMPT_PATH = LAB / "llm_prompt.txt"
