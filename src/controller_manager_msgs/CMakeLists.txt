# The subset of ros2_control's controller_manager_msgs (jazzy) that pupper_bt and its Pupper v3
# emulator use. Built by scripts/build_ros2_interfaces.sh; see NOTICE for the source.
cmake_minimum_required(VERSION 3.16)
project(controller_manager_msgs)

find_package(ament_cmake REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(rosidl_default_generators REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  msg/ChainConnection.msg
  msg/ControllerState.msg
  srv/ListControllers.srv
  srv/SwitchController.srv
  DEPENDENCIES builtin_interfaces
)
ament_export_dependencies(rosidl_default_runtime)
ament_package()
