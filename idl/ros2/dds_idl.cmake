# The project's IDL in the form ROS 2 gives a message package on DDS (what rosidl_generator_dds_idl
# writes for dsr_msgs/msg/*.msg): module dsr_msgs::msg::dds_, each type's name followed by '_',
# the same members in the same order, so the CDR layout is the very same. Derived at build time,
# never written by hand, so it cannot drift from idl/dsr_messages.idl.
#   cmake -DIN=idl/dsr_messages.idl -DOUT=dsr_msgs_ros2.idl -P idl/ros2/dds_idl.cmake
file(READ "${IN}" idl)
string(REPLACE "module dsr_msgs {" "module dsr_msgs { module msg { module dds_ {" idl "${idl}")
# Every struct and enum name gets its '_', and so does the one member typed by the enum.
string(REGEX REPLACE "(struct|enum) ([A-Za-z]+) {" "\\1 \\2_ {" idl "${idl}")
string(REGEX REPLACE "([ \n])ControlKind kind;" "\\1ControlKind_ kind;" idl "${idl}")
string(REGEX REPLACE "};[ \n]*$" "}; }; };\n" idl "${idl}")
file(WRITE "${OUT}.tmp" "// Generated from ${IN} by idl/ros2/dds_idl.cmake: do not edit.\n${idl}")
file(RENAME "${OUT}.tmp" "${OUT}")
