"""The safety filter: sanitize_commands(raw_commands) validates LLM output before the robot sees it.

It is pupper_bt's own gate, re-exported. It accepts a string or a list of lines and returns the
validated plan: only allowed commands, in order, or exactly [STOP] if anything else was in the
answer (the rejected items and the reason are kept on the plan).

    >>> plan = sanitize_commands("MOVE_FORWARD\\nTURN_LEFT".splitlines())
    >>> plan.names
    ['MOVE_FORWARD', 'TURN_LEFT']
"""

import _pupper_path  # noqa: F401  (makes pupper_bt importable from a checkout)
from pupper_bt import Plan, load_config, sanitize_commands

from _pupper_path import CONFIG_PATH

__all__ = ["sanitize_commands", "Plan", "ALLOWED_COMMANDS"]

ALLOWED_COMMANDS = load_config(CONFIG_PATH).allowed
