"""KarelPupper(mode="mock" | "sim" | "real"): the lab's high-level robot API.

    robot = KarelPupper(mode="mock")
    robot.stand(); robot.move_forward(); robot.turn_left(); robot.wave(); robot.sit(); robot.stop()

mock prints "[MOCK PUPPER] ..."; sim drives the ROS 2 simulator (start `python -m pupper_bt.sim`
first) through the ROS 2 bridge; real drives a Pupper v3 through its own interface (walking
controller, cmd_vel_mux, animations: the robots.pupper-v3 section of commands_config.json) - only
under instructor supervision, after the simulator works (see README.md, "On the real robot"). Each method runs one command to
completion, with its timeout and STOP fallback, using the speeds in commands_config.json. A
command that file adds has its method too: LIE_DOWN -> robot.lie_down(), or robot.do("LIE_DOWN").
"""

import _pupper_path  # noqa: F401
from pupper_bt import KarelPupper as _KarelPupper

from _pupper_path import load_lab_config

__all__ = ["KarelPupper"]


class KarelPupper(_KarelPupper):
    """pupper_bt's KarelPupper, configured from this folder's commands_config.json."""

    def __init__(self, mode="mock", **options):
        if "config" not in options:
            options["config"] = load_lab_config()
        super().__init__(mode, **options)
