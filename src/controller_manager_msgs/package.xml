<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <!-- A subset of ros2_control's controller_manager_msgs (Jazzy), built here because the
       package is not on PyPI; on a robot with ROS 2 Jazzy the system package is used instead.
       Same name, same version and byte-identical definitions, so the types match on the wire. -->
  <name>controller_manager_msgs</name>
  <version>4.46.0</version>
  <description>SwitchController, ListControllers, ControllerState and ChainConnection from
    ros2_control's controller_manager_msgs (jazzy branch), vendored by pupper_bt.</description>
  <maintainer email="pupper_bt@example.org">pupper_bt</maintainer>
  <license>Apache-2.0</license>
  <url>https://github.com/ros-controls/ros2_control</url>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <build_depend>builtin_interfaces</build_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
