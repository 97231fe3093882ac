# A ROS 2 package, built in a ROS 2 workspace (colcon), not by this repository's CMake: the
# messages of idl/dsr_messages.idl, member for member, so their CDR layout is the run's.
cmake_minimum_required(VERSION 3.8)
project(dsr_msgs)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME}
  msg/AgentState.msg msg/SourceValue.msg msg/Record.msg msg/Control.msg msg/Custody.msg
  msg/AgentReport.msg msg/MonitorBeat.msg)
ament_package()
