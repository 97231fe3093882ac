# Unit tests: the core library (dsr_unit_tests), the distributed-run option table
# (dsr_option_tests) and dsr-sim's command line (dsr_cli_tests). All are fast and deterministic,
# link no DDS, and carry the ctest label `unit`.

add_executable(dsr_unit_tests
  bad_graphs.cpp
  custody_test.cpp
  dsr_law_test.cpp
  graph_test.cpp
  inbox_test.cpp
  laplacian_test.cpp
  metrics_test.cpp
  profile_test.cpp
  reference.cpp
  scenario_test.cpp
  temp_dir.cpp
  trajectory_test.cpp
  transport_impairment_test.cpp
  tuning_test.cpp)
target_link_libraries(dsr_unit_tests PRIVATE dsr::core GTest::gtest_main dsr_warnings)
gtest_discover_tests(dsr_unit_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS unit TIMEOUT 120)

add_executable(dsr_option_tests run_options_test.cpp)
target_link_libraries(dsr_option_tests PRIVATE dsr::cli GTest::gtest_main dsr_warnings)
gtest_discover_tests(dsr_option_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS unit TIMEOUT 120)

# The impaired transport's reading of RTPS datagrams: its source alone, no Fast DDS.
add_executable(dsr_rtps_datagram_tests rtps_datagram_test.cpp ${PROJECT_SOURCE_DIR}/dds/src/rtps_datagram.cpp)
target_include_directories(dsr_rtps_datagram_tests PRIVATE ${PROJECT_SOURCE_DIR}/dds/include)
target_link_libraries(dsr_rtps_datagram_tests PRIVATE GTest::gtest_main dsr_warnings)
gtest_discover_tests(dsr_rtps_datagram_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS unit TIMEOUT 60)

# Runs the dsr-sim binary as a child process and checks its exit status, stderr and outputs.
add_executable(dsr_cli_tests
  bad_graphs.cpp
  child_process.cpp
  cli_test.cpp
  temp_dir.cpp)
target_link_libraries(dsr_cli_tests PRIVATE GTest::gtest_main dsr_warnings)
target_compile_definitions(dsr_cli_tests PRIVATE DSR_SIM_PATH="$<TARGET_FILE:dsr-sim>")
add_dependencies(dsr_cli_tests dsr-sim)
gtest_discover_tests(dsr_cli_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS unit TIMEOUT 120)

# The DDS domain lease of the multi-process tests and the benchmark (support/domain_lease.hpp),
# each test in a private lock directory, and the /dev/shm owners told by name (processes.hpp).
add_executable(dsr_support_tests domain_lease_test.cpp shared_memory_test.cpp temp_dir.cpp)
target_link_libraries(dsr_support_tests PRIVATE dsr::support GTest::gtest_main dsr_warnings)
gtest_discover_tests(dsr_support_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS unit TIMEOUT 60)
