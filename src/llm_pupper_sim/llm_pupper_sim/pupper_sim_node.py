"""``ros2 run llm_pupper_sim pupper_sim_node``: the simulator node alone (no marker).

The physics, topics and printed lines are pupper_bt's (:mod:`pupper_bt.ros2.sim_node`), the same
model as ``python -m pupper_bt.sim`` and ``--backend sim``; this package only gives them the
lab's ROS 2 names. pupper_bt must be importable (``pip install -e .`` in the venv that runs ROS).
"""

import sys


def main(argv=None):
    try:
        from pupper_bt.ros2.sim_node import run_nodes
    except ImportError as exc:
        print(f"error: pupper_bt is not importable ({exc}): pip install -e <repository root> "
              f"in this Python", file=sys.stderr)
        return 2
    return run_nodes(argv, sim=True, marker=False, prog="pupper_sim_node")


if __name__ == "__main__":
    sys.exit(main())
