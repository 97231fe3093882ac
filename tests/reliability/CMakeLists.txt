# Faults over loopback (processes killed mid-run) and DDS Security. Label `reliability`. The
# multi-process tests derive from tests/support/process_test.hpp (dsr_process_test): every test a
# DDS domain of its own, leased (support/domain_lease.hpp), whatever else runs on the machine.
add_executable(dsr_reliability_tests fault_test.cpp)
target_link_libraries(dsr_reliability_tests PRIVATE dsr_process_test GTest::gtest_main dsr_warnings)
gtest_discover_tests(dsr_reliability_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS reliability TIMEOUT 300 RESOURCE_LOCK dsr_processes)

# The monitor killed, required, restarted and doubled: monitor_fault_test.cpp.
add_executable(dsr_monitor_fault_tests monitor_fault_test.cpp)
target_link_libraries(dsr_monitor_fault_tests PRIVATE dsr_process_test GTest::gtest_main dsr_warnings)
gtest_discover_tests(dsr_monitor_fault_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS reliability TIMEOUT 300 RESOURCE_LOCK dsr_processes)

# DDS Security: certificates made by security/make-security.sh in the test fixture, and a
# test-only participant that tries to read, inject and impersonate.
add_executable(dsr-security-probe security_probe.cpp)
target_link_libraries(dsr-security-probe PRIVATE dsr::node dsr_warnings)
add_executable(dsr_security_tests security_test.cpp)
find_package(OpenSSL REQUIRED)  # to read the certificates' subjects as Fast DDS does
target_link_libraries(dsr_security_tests PRIVATE dsr_process_test OpenSSL::Crypto GTest::gtest_main dsr_warnings)
target_compile_definitions(dsr_security_tests PRIVATE
  DSR_PROBE="$<TARGET_FILE:dsr-security-probe>"
  DSR_MAKE_SECURITY="${PROJECT_SOURCE_DIR}/security/make-security.sh")
add_dependencies(dsr_security_tests dsr-security-probe)
gtest_discover_tests(dsr_security_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS reliability TIMEOUT 300 RESOURCE_LOCK dsr_processes)

# Bad input at start and on the wire: a duplicate agent id, a different scenario, forged samples
# (written by dsr-security-probe --inject).
add_executable(dsr_wire_tests wire_test.cpp)
target_link_libraries(dsr_wire_tests PRIVATE dsr_process_test GTest::gtest_main dsr_warnings)
target_compile_definitions(dsr_wire_tests PRIVATE DSR_PROBE="$<TARGET_FILE:dsr-security-probe>")
add_dependencies(dsr_wire_tests dsr-security-probe)
gtest_discover_tests(dsr_wire_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS reliability TIMEOUT 120 RESOURCE_LOCK dsr_processes)

# --on-fault wait and dsr-agent --resume: a killed agent resumed, the run bit-identical.
add_executable(dsr_fault_wait_tests fault_wait_test.cpp)
target_link_libraries(dsr_fault_wait_tests PRIVATE dsr_process_test GTest::gtest_main dsr_warnings)
gtest_discover_tests(dsr_fault_wait_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS reliability TIMEOUT 300 RESOURCE_LOCK dsr_processes)

# The watchdog: a process with a stuck main thread is ended, status 5; an exception escaping
# a thread, status 6.
add_executable(dsr-watchdog-probe watchdog_probe.cpp)
target_link_libraries(dsr-watchdog-probe PRIVATE dsr::node dsr::cli dsr_warnings)
add_executable(dsr_watchdog_tests watchdog_test.cpp)
target_link_libraries(dsr_watchdog_tests PRIVATE dsr::support GTest::gtest_main dsr_warnings)
target_compile_definitions(dsr_watchdog_tests PRIVATE DSR_WATCHDOG_PROBE="$<TARGET_FILE:dsr-watchdog-probe>")
add_dependencies(dsr_watchdog_tests dsr-watchdog-probe)
gtest_discover_tests(dsr_watchdog_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS reliability TIMEOUT 60)

# The DDS layer's guard: an exception in a sample callback becomes the participant's failure.
add_executable(dsr_dds_failure_tests dds_failure_test.cpp)
target_link_libraries(dsr_dds_failure_tests PRIVATE dsr::dds dsr::support GTest::gtest_main dsr_warnings)
gtest_discover_tests(dsr_dds_failure_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS reliability TIMEOUT 60)

# The real-time clock's writer threads (node/include/dsr/node/writer_thread.hpp): no DDS, no processes.
add_executable(dsr_writer_thread_tests writer_thread_test.cpp)
target_link_libraries(dsr_writer_thread_tests PRIVATE dsr::node GTest::gtest_main dsr_warnings)
gtest_discover_tests(dsr_writer_thread_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS reliability TIMEOUT 60)
