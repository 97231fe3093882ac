# Faults over loopback: processes killed mid-run. Label `reliability`.
add_executable(dsr_reliability_tests fault_test.cpp)
target_link_libraries(dsr_reliability_tests PRIVATE dsr::support GTest::gtest_main dsr_warnings)
target_compile_definitions(dsr_reliability_tests PRIVATE
  DSR_AGENT="$<TARGET_FILE:dsr-agent>"
  DSR_SOURCE="$<TARGET_FILE:dsr-source>"
  DSR_MONITOR="$<TARGET_FILE:dsr-monitor>")
add_dependencies(dsr_reliability_tests dsr-agent dsr-source dsr-monitor)
gtest_discover_tests(dsr_reliability_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS reliability TIMEOUT 300 RESOURCE_LOCK dsr_processes)
