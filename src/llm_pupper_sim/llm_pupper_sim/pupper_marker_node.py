"""``ros2 run llm_pupper_sim pupper_marker_node``: /pupper/sim_pose in, /pupper/marker out.

Prints ``Pupper RViz marker node started.``; the node is :mod:`pupper_bt.ros2.marker_node`, found
as :mod:`llm_pupper_sim._pupper_bt` explains.
"""

import sys

from llm_pupper_sim._pupper_bt import run


def main():
    return run(sim=False, marker=True, prog="pupper_marker_node",
               module_args=["pupper_bt.marker"])


if __name__ == "__main__":
    sys.exit(main())
