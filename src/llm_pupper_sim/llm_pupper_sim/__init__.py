"""The lab's simulator package: thin ROS 2 entry points over pupper_bt (see pupper_bt.ros2)."""
