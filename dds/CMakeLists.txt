# The thin DDS layer: participant with the safe loopback default, typed endpoints, QoS, and the
# run-control protocol (start barrier, end, abort). No mathematics.
add_library(dsr_dds STATIC src/impaired_transport.cpp src/participant.cpp src/qos.cpp src/rtps_datagram.cpp
            src/placement.cpp src/port_claim.cpp src/run_control.cpp src/wire_transport.cpp)
add_library(dsr::dds ALIAS dsr_dds)
add_library(DsrConsensus::dds ALIAS dsr_dds)  # the name find_package(DsrConsensus COMPONENTS dds) gives
target_include_directories(dsr_dds PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dsr_dds PUBLIC dsr::config dsr::idl dsr::protocol dsr::sync fastrtps PRIVATE $<BUILD_INTERFACE:dsr_warnings>)
set_target_properties(dsr_dds PROPERTIES EXPORT_NAME dds)
