# The thin DDS layer: participant with the safe loopback default, typed endpoints, QoS, and the
# run-control protocol (start barrier, end, abort). No mathematics.
add_library(dsr_dds STATIC src/impaired_transport.cpp src/participant.cpp src/qos.cpp src/rtps_datagram.cpp
            src/run_control.cpp)
add_library(dsr::dds ALIAS dsr_dds)
target_include_directories(dsr_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dsr_dds PUBLIC dsr::idl dsr::protocol fastrtps PRIVATE dsr_warnings)
