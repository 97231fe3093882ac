# Unit tests of the protocol machines (dsr::protocol): events in with a time advanced by hand,
# effects out. No DDS, no threads, no clock; label `unit`.

add_executable(dsr_protocol_monitor_tests monitor_machine_test.cpp)
target_link_libraries(dsr_protocol_monitor_tests PRIVATE dsr::protocol GTest::gtest_main)
gtest_discover_tests(dsr_protocol_monitor_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS unit TIMEOUT 60)
