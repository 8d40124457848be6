"""A faithful emulator of the stock Pupper v3's ROS 2 interface: ``python -m pupper_bt.emulator``.

What pupper_bt's ``pupper-v3`` backend talks to on a real robot, reproduced in one rclpy process
so that backend can be tested across processes here: cmd_vel_mux (:mod:`.mux`), controller_manager's
switch/list services (:mod:`.controllers`), neural_controller (:mod:`.neural`), the animation node
(:mod:`.animation`), the joystick's e-stop node and the body they move (:mod:`.robot`), on ROS in
:mod:`.node`. The robot's names and timings are data (``pupper_v3.json``, :mod:`.profile`).
What it cannot reproduce: the policy's real gait (the pose integrates the commanded velocity, faded
in as the policy's actions are), falls, the robot's sluggishness below 0.4 m/s, and hardware faults.
"""

from .animation import Animation, AnimationPlayer, load_animations
from .controllers import ControllerManager, SwitchResult
from .mux import CmdVelMux, Velocity
from .neural import NeuralController
from .profile import EmulatorProfile, load_profile
from .robot import EmulatedRobot

__all__ = [
    "Animation",
    "AnimationPlayer",
    "CmdVelMux",
    "ControllerManager",
    "EmulatedRobot",
    "EmulatorProfile",
    "NeuralController",
    "SwitchResult",
    "Velocity",
    "load_animations",
    "load_profile",
]
