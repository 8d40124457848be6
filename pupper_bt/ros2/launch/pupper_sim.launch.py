"""Launch the Pupper simulator on a full ROS 2 install: ``ros2 launch <path>/pupper_sim.launch.py``.

Optional arguments: ``namespace:=pupper2 rate:=10``. It runs ``python3 -m pupper_bt.sim`` in the
current environment, so activate the venv that has pupper_bt first (made with
``--system-site-packages`` so it also sees the system rclpy). This file needs the ``launch``
package of a real ROS 2 install; the PyPI rclpy used by the test-suite does not ship it, so the
suite only checks that this file compiles. ``python -m pupper_bt.sim`` does the same without it.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess
from launch.substitutions import LaunchConfiguration


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription([
        DeclareLaunchArgument("namespace", default_value="",
                              description="put the topics under /NAMESPACE/"),
        DeclareLaunchArgument("rate", default_value="10.0", description="pose rate in Hz"),
        ExecuteProcess(
            cmd=["python3", "-m", "pupper_bt.sim",
                 ["--namespace=", LaunchConfiguration("namespace")],
                 ["--rate=", LaunchConfiguration("rate")]],
            output="screen",
        ),
    ])
