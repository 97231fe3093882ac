# Multi-process tests over loopback: the real programs, compared with dsr-sim.
add_executable(dsr_integration_tests distributed_test.cpp)
target_link_libraries(dsr_integration_tests PRIVATE dsr_process_test GTest::gtest_main dsr_warnings)
target_compile_definitions(dsr_integration_tests PRIVATE
  DSR_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
  DSR_PROFILES="${PROJECT_SOURCE_DIR}/launch/profiles")
# Serial: each test runs up to 27 processes on this 2-core machine, and checks /dev/shm.
gtest_discover_tests(dsr_integration_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS integration TIMEOUT 300 RESOURCE_LOCK dsr_processes)

# The strongest loopback check: a fresh network namespace holding only `lo`.
add_test(NAME integration.netns_loopback_only
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/in_netns.sh $<TARGET_FILE:dsr_integration_tests>
          --gtest_filter=DistributedRun.RunsInANetworkNamespaceWithOnlyLoopback)
set_tests_properties(integration.netns_loopback_only PROPERTIES
  LABELS integration TIMEOUT 300 RESOURCE_LOCK dsr_processes SKIP_RETURN_CODE 77)

# The README's main command, end to end on a small graph.
add_test(NAME integration.launch_script
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/launch_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(integration.launch_script PROPERTIES
  LABELS integration TIMEOUT 300 RESOURCE_LOCK dsr_processes)

# Three hosts as network namespaces on a bridge, Fast DDS's discovery server on one (needs root).
add_test(NAME integration.multihost_namespaces
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multihost_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(integration.multihost_namespaces PROPERTIES
  LABELS integration TIMEOUT 300 RESOURCE_LOCK dsr_processes SKIP_RETURN_CODE 77)

# The benchmark end to end, small and twice, then beside a baseline of this build's own programs
# (its figures are printed, never asserted).
add_test(NAME integration.bench_smoke
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_smoke_test.sh $<TARGET_FILE:dsr-bench> $<TARGET_FILE:dsr-agent>
          $<TARGET_FILE:dsr-source> $<TARGET_FILE:dsr-monitor> $<TARGET_FILE:dsr-sim>)
set_tests_properties(integration.bench_smoke PROPERTIES
  LABELS integration TIMEOUT 420 RESOURCE_LOCK dsr_processes)

# launch/run.sh --sweep: a small beta sweep, every point a distributed run, bit-identical.
add_test(NAME integration.sweep_script
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(integration.sweep_script PROPERTIES
  LABELS integration TIMEOUT 300 RESOURCE_LOCK dsr_processes)

# dsr-floor, the benchmark's floor without middleware: bit-identical to dsr-sim, a killed agent
# or SIGINT ends it cleanly.
add_test(NAME integration.floor
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/floor_test.sh $<TARGET_FILE:dsr-floor> $<TARGET_FILE:dsr-sim>
          ${PROJECT_SOURCE_DIR}/tests/data)
set_tests_properties(integration.floor PROPERTIES
  LABELS integration TIMEOUT 180 RESOURCE_LOCK dsr_processes)
