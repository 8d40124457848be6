"""ROS 2 pieces: the bridge the ``ros2`` backend drives and the Pupper simulator node.

Nothing here imports rclpy at import time; each module imports it when a node is actually opened,
so the rest of pupper_bt works on machines without ROS.
"""
