# Unit tests of the protocol machines (dsr::protocol): events in with a time advanced by hand,
# effects out. No DDS, no threads, no clock; milliseconds each; label `unit`.
function(dsr_protocol_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE dsr::protocol GTest::gtest_main dsr_warnings)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST PROPERTIES LABELS unit TIMEOUT 60)
endfunction()

dsr_protocol_test(dsr_protocol_agent_tests agent_machine_test.cpp participant_ids_test.cpp)
target_compile_definitions(dsr_protocol_agent_tests PRIVATE DSR_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
dsr_protocol_test(dsr_protocol_monitor_tests monitor_machine_test.cpp staleness_test.cpp)
dsr_protocol_test(dsr_protocol_source_tests control_book_test.cpp source_machine_test.cpp source_pause_test.cpp)
