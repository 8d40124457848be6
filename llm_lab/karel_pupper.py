"""KarelPupper(mode="mock" | "sim" | "real"): the lab's high-level robot API.

    robot = KarelPupper(mode="mock")
    robot.stand(); robot.move_forward(); robot.turn_left(); robot.wave(); robot.sit(); robot.stop()

mock prints "[MOCK PUPPER] ..."; sim drives the ROS 2 simulator (start `python -m pupper_bt.sim`
first) through the ROS 2 bridge; real drives a Pupper v3 through its own interface (walking
controller, cmd_vel_mux, animations: the robots.pupper-v3 section of commands_config.json) - only
under instructor supervision, after the simulator works (see README.md, "On the real robot"). Each method runs one command to
completion, with its timeout and STOP fallback, using the speeds in commands_config.json. A
command that file adds has its method too: LIE_DOWN -> robot.lie_down().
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

    def __getattr__(self, name):
        # robot.lie_down() for a command commands_config.json adds, with no code change for it.
        config = self.__dict__.get("config")
        if config is not None and not name.startswith("_") and config.is_enabled(name.upper()):
            return lambda: self.run([name.upper()])
        raise AttributeError(f"KarelPupper has no method {name!r} (and commands_config.json no "
                             f"command {name.upper()})")
