# The protocol machines (protocol/), driven event by event on a fake clock: no DDS, no threads,
# milliseconds each. Label `unit`.
add_executable(dsr_protocol_source_tests
  control_book_test.cpp
  source_machine_test.cpp
  source_pause_test.cpp)
target_link_libraries(dsr_protocol_source_tests PRIVATE dsr::protocol GTest::gtest_main dsr_warnings)
gtest_discover_tests(dsr_protocol_source_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS unit TIMEOUT 60)
