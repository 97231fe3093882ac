<?xml version="1.0"?>
<package format="3">
  <name>dsr_msgs</name>
  <version>0.1.0</version>
  <description>The wire types of a distributed DSR consensus run (idl/dsr_messages.idl), as ROS 2
    messages, so ROS 2 tools can echo a run started with --interop --ros2-names.</description>
  <maintainer email="dsr@example.org">dsr</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
