"""``ros2 launch llm_pupper_sim pupper_sim.launch.py``: the simulator and its RViz marker node.

Prints (both nodes, output on the screen)::

    Pupper ROS2 simulator started. Listening on /cmd_vel and /pupper/high_level_command.
    Pupper RViz marker node started.
    pose x=0.00, y=0.00, theta=0.00, state=STAND

Needs a ROS 2 Jazzy install (``launch``/``launch_ros`` are not on PyPI) and pupper_bt importable by
the Python that runs the nodes. Without ROS, ``python -m pupper_bt.sim`` runs the same two nodes.
"""

from launch import LaunchDescription
from launch_ros.actions import Node


def generate_launch_description():
    return LaunchDescription([
        Node(package="llm_pupper_sim", executable="pupper_sim_node", name="pupper_sim",
             output="screen"),
        Node(package="llm_pupper_sim", executable="pupper_marker_node", name="pupper_marker",
             output="screen"),
    ])
