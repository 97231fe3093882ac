# Shared plumbing of the three DDS programs: their typed options, stop signals, timing, and the
# edge between DDS and the protocol machines.
add_library(dsr_node STATIC src/clock.cpp src/convert.cpp src/custody_publisher.cpp src/run_identity.cpp src/scheduling.cpp src/watchdog.cpp src/forked.cpp src/hub_participants.cpp src/node_options.cpp)
add_library(dsr::node ALIAS dsr_node)
target_include_directories(dsr_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dsr_node PUBLIC dsr::cli dsr::dds dsr::protocol PRIVATE dsr::support dsr_warnings)
