# A ROS 2 package (colcon build in a ROS 2 workspace); not part of this project's build.
cmake_minimum_required(VERSION 3.8)
project(fleet_msgs)
find_package(ament_cmake REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(rosidl_default_generators REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME}
  msg/Vector2.msg msg/AgentState.msg msg/AgentCommand.msg msg/AgentStatus.msg
  msg/TickDiagnostics.msg msg/Wall.msg msg/World.msg
  DEPENDENCIES builtin_interfaces)
ament_package()
