<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>llm_pupper_sim</name>
  <version>0.1.0</version>
  <description>The lab's minimal Pupper simulator: subscribes /cmd_vel and /pupper/high_level_command,
    publishes /pupper/sim_pose and /pupper/marker. The physics is pupper_bt's kinematic model.</description>
  <maintainer email="pupper_bt@example.invalid">pupper_bt</maintainer>
  <license>MIT</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
