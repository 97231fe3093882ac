# Unit tests of the protocol machines (protocol/): a fake clock, no DDS, milliseconds each.
add_executable(dsr_protocol_agent_tests agent_machine_test.cpp)
target_link_libraries(dsr_protocol_agent_tests PRIVATE dsr::protocol GTest::gtest_main dsr_warnings)
gtest_discover_tests(dsr_protocol_agent_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS unit TIMEOUT 60)
