"""The safety filter: sanitize_commands(raw_commands) validates LLM output before the robot sees it.

It is pupper_bt's own gate, bound to this folder's commands_config.json: only the commands that file
lists are allowed (remove WAVE and a WAVE answer is refused: "WAVE is disabled in
commands_config.json"), and a plan longer than its max_commands is refused. It accepts a string or
a list of lines and returns the validated plan: only allowed commands, in order, or exactly [STOP]
if anything else was in the answer (the rejected items and the reason are kept on the plan).

    >>> plan = sanitize_commands("MOVE_FORWARD\\nTURN_LEFT".splitlines())
    >>> plan.names
    ['MOVE_FORWARD', 'TURN_LEFT']
"""

import _pupper_path  # noqa: F401  (makes pupper_bt importable from a checkout)
from pupper_bt import Plan, sanitize_commands as _sanitize_commands

from _pupper_path import load_lab_config

__all__ = ["sanitize_commands", "Plan", "ALLOWED_COMMANDS", "CONFIG"]

CONFIG = load_lab_config()
ALLOWED_COMMANDS = CONFIG.allowed


def sanitize_commands(raw_commands, max_commands=None):
    """Validate raw LLM output against this folder's commands_config.json (its max_commands unless given)."""
    return _sanitize_commands(raw_commands, config=CONFIG, max_commands=max_commands)
