"""``ros2 run llm_pupper_sim pupper_sim_node``: the simulator node alone (no marker).

The physics, topics and printed lines are pupper_bt's (:mod:`pupper_bt.ros2.sim_node`), the same
model as ``python -m pupper_bt.sim`` and ``--backend sim``; this package only gives them the
lab's ROS 2 names. pupper_bt is found as :mod:`llm_pupper_sim._pupper_bt` explains.
"""

import sys

from llm_pupper_sim._pupper_bt import run


def main():
    return run(sim=True, marker=False, prog="pupper_sim_node",
               module_args=["pupper_bt.sim", "--no-marker"])


if __name__ == "__main__":
    sys.exit(main())
