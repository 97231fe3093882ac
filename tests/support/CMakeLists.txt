# The fixture of every multi-process test (process_test.hpp): its directory, DDS domain lease,
# network, kills, /dev/shm check and dsr-sim reference. The programs it starts are built first.
add_library(dsr_process_test STATIC process_test.cpp)
target_include_directories(dsr_process_test PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dsr_process_test PUBLIC dsr::support GTest::gtest PRIVATE dsr_warnings)
target_compile_definitions(dsr_process_test PUBLIC
  DSR_AGENT="$<TARGET_FILE:dsr-agent>"
  DSR_SOURCE="$<TARGET_FILE:dsr-source>"
  DSR_MONITOR="$<TARGET_FILE:dsr-monitor>"
  DSR_SIM="$<TARGET_FILE:dsr-sim>")
add_dependencies(dsr_process_test dsr-agent dsr-source dsr-monitor dsr-sim)
