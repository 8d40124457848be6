"""execute_commands(robot, commands): run validated commands on a KarelPupper, as one behaviour tree.

Only ever pass it the output of sanitize_commands(): the tree runs each command with its timeout,
stops the robot if one fails, and never runs the rest of a failed plan.
"""

import _pupper_path  # noqa: F401
from pupper_bt import execute_commands

__all__ = ["execute_commands"]
