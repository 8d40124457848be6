"""``python -m pupper_bt.sim``: the Pupper ROS 2 simulator (see :mod:`pupper_bt.ros2.sim_node`)."""

from __future__ import annotations

from .ros2.launch import main

if __name__ == "__main__":
    raise SystemExit(main())
