"""``ros2 run llm_pupper_sim pupper_marker_node``: /pupper/sim_pose in, /pupper/marker out.

Prints ``Pupper RViz marker node started.``; the node is :mod:`pupper_bt.ros2.marker_node`.
"""

import sys


def main(argv=None):
    try:
        from pupper_bt.ros2.sim_node import run_nodes
    except ImportError as exc:
        print(f"error: pupper_bt is not importable ({exc}): pip install -e <repository root> "
              f"in this Python", file=sys.stderr)
        return 2
    return run_nodes(argv, sim=False, marker=True, prog="pupper_marker_node")


if __name__ == "__main__":
    sys.exit(main())
