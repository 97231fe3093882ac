# Unit tests of the protocol machines (dsr::protocol): events in with a time advanced by hand,
# effects out. No DDS, no threads, no clock; milliseconds each; label `unit`.
foreach(role agent monitor)
  add_executable(dsr_protocol_${role}_tests ${role}_machine_test.cpp)
  target_link_libraries(dsr_protocol_${role}_tests PRIVATE dsr::protocol GTest::gtest_main dsr_warnings)
  gtest_discover_tests(dsr_protocol_${role}_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS unit TIMEOUT 60)
endforeach()
