# Unit tests: the core library (dsr_unit_tests), the distributed-run option table
# (dsr_option_tests) and dsr-sim's command line (dsr_cli_tests). All are fast and deterministic,
# link no DDS, and carry the ctest label `unit`.

add_executable(dsr_unit_tests
  adaptive_beta_test.cpp
  bad_graphs.cpp
  custody_test.cpp
  delay_test.cpp
  delay_stability_test.cpp
  dsr_law_test.cpp
  fit_test.cpp
  graph_generators_test.cpp
  graph_test.cpp
  inbox_test.cpp
  laplacian_test.cpp
  measured_delay_test.cpp
  metrics_test.cpp
  number_format_test.cpp
  profile_test.cpp
  reference.cpp
  scenario_test.cpp
  spectrum_cache_test.cpp
  swarm_metrics_test.cpp
  temp_dir.cpp
  trajectory_test.cpp
  transport_impairment_test.cpp
  tuning_test.cpp
  vector_scenario_test.cpp)
target_link_libraries(dsr_unit_tests PRIVATE dsr::core GTest::gtest_main dsr_warnings)
target_compile_definitions(dsr_unit_tests PRIVATE DSR_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
gtest_discover_tests(dsr_unit_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS unit TIMEOUT 120)

add_executable(dsr_option_tests program_options_test.cpp run_options_test.cpp version_test.cpp)
# The DDS and node layers' plain headers (dds_options.hpp, names.hpp, node_options.hpp), whose
# defaults and enums the tables share: headers only, no Fast DDS linked.
target_include_directories(dsr_option_tests PRIVATE ${PROJECT_SOURCE_DIR}/dds/include ${PROJECT_SOURCE_DIR}/node/include)
target_link_libraries(dsr_option_tests PRIVATE dsr::cli GTest::gtest_main dsr_warnings)
target_compile_definitions(dsr_option_tests PRIVATE DSR_PROJECT_VERSION="${PROJECT_VERSION}")
gtest_discover_tests(dsr_option_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS unit TIMEOUT 120)

# The impaired transport's reading of RTPS datagrams: its source alone, no Fast DDS.
add_executable(dsr_rtps_datagram_tests rtps_datagram_test.cpp ${PROJECT_SOURCE_DIR}/dds/src/rtps_datagram.cpp)
target_include_directories(dsr_rtps_datagram_tests PRIVATE ${PROJECT_SOURCE_DIR}/dds/include)
target_link_libraries(dsr_rtps_datagram_tests PRIVATE GTest::gtest_main dsr_warnings)
gtest_discover_tests(dsr_rtps_datagram_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS unit TIMEOUT 60)

# The participant-id blocks of the runs on one host: its source alone, no Fast DDS.
add_executable(dsr_port_claim_tests port_claim_test.cpp temp_dir.cpp ${PROJECT_SOURCE_DIR}/dds/src/port_claim.cpp)
target_include_directories(dsr_port_claim_tests PRIVATE ${PROJECT_SOURCE_DIR}/dds/include)
target_link_libraries(dsr_port_claim_tests PRIVATE GTest::gtest_main dsr_warnings)
# One at a time: each case probes and binds the same domains' UDP ports, and ctest -j would let
# one case's probe see another's socket as a port held by another program.
gtest_discover_tests(dsr_port_claim_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS unit TIMEOUT 60 RESOURCE_LOCK dsr_port_claim_udp_ports)

# The placement of a run's processes on hosts: its source alone, no Fast DDS.
add_executable(dsr_placement_tests placement_test.cpp ${PROJECT_SOURCE_DIR}/dds/src/placement.cpp)
target_include_directories(dsr_placement_tests PRIVATE ${PROJECT_SOURCE_DIR}/dds/include)
target_link_libraries(dsr_placement_tests PRIVATE GTest::gtest_main dsr::protocol dsr_warnings)
gtest_discover_tests(dsr_placement_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS unit TIMEOUT 60)

# Runs the dsr-sim binary as a child process and checks its exit status, stderr and outputs.
add_executable(dsr_cli_tests
  bad_graphs.cpp
  child_process.cpp
  cli_test.cpp
  temp_dir.cpp)
target_link_libraries(dsr_cli_tests PRIVATE dsr::support GTest::gtest_main dsr_warnings)
target_compile_definitions(dsr_cli_tests PRIVATE DSR_SIM_PATH="$<TARGET_FILE:dsr-sim>")
add_dependencies(dsr_cli_tests dsr-sim)
gtest_discover_tests(dsr_cli_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS unit TIMEOUT 120)

# The DDS domain lease of the multi-process tests and the benchmark (support/domain_lease.hpp), the
# one fork (support/fork.hpp),
# each test in a private lock directory, the /dev/shm owners told by name and a process's CPU (processes.hpp).
add_executable(dsr_support_tests domain_lease_test.cpp fork_test.cpp process_cpu_test.cpp shared_memory_test.cpp temp_dir.cpp)
target_link_libraries(dsr_support_tests PRIVATE dsr::support GTest::gtest_main dsr_warnings)
gtest_discover_tests(dsr_support_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS unit TIMEOUT 60)

# The sweep library (dsr::sweep): lists, points, rows, the CSV, the fits and the figure's text.
add_executable(dsr_sweep_tests sweep_test.cpp)
target_link_libraries(dsr_sweep_tests PRIVATE dsr::sweep GTest::gtest_main dsr_warnings)
gtest_discover_tests(dsr_sweep_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS unit TIMEOUT 120)

# dsr::sync: the annotated mutex, its scoped lock and condition variable (docs/concurrency.md).
add_executable(dsr_sync_tests sync_test.cpp semaphore_post_test.cpp)
target_link_libraries(dsr_sync_tests PRIVATE dsr::sync dsr_semaphore_post GTest::gtest_main dsr_warnings)
gtest_discover_tests(dsr_sync_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS unit TIMEOUT 60)

# The ROS 2 messages shipped for --ros2-names (idl/ros2/dsr_msgs) declare the IDL's members.
add_test(NAME unit.ros2_msgs_match_idl
  COMMAND ${CMAKE_COMMAND} -DIDL=${PROJECT_SOURCE_DIR}/idl/dsr_messages.idl
          -DMSG_DIR=${PROJECT_SOURCE_DIR}/idl/ros2/dsr_msgs/msg -P ${PROJECT_SOURCE_DIR}/idl/ros2/check_msgs.cmake)
set_tests_properties(unit.ros2_msgs_match_idl PROPERTIES LABELS unit TIMEOUT 30)

# Every program's --version against the versions CMake found (the project() call, Fast DDS's).
if(DSR_WITH_DDS)
  set(programs)
  foreach(program dsr-sim dsr-agent dsr-source dsr-monitor dsr-bench dsr-pingpong dsr-clock-floor)
    list(APPEND programs ${program}=$<TARGET_FILE:${program}>)
  endforeach()
  add_test(NAME unit.program_versions
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/version_test.sh ${PROJECT_VERSION} ${fastrtps_VERSION} ${programs})
  set_tests_properties(unit.program_versions PROPERTIES LABELS unit TIMEOUT 60)
endif()

# The generator of docs/figures/delay-loss (launch/delay-loss.sh), its model part on a few points.
add_test(NAME unit.delay_loss_figure
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/delay_loss_figure_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(unit.delay_loss_figure PROPERTIES LABELS unit TIMEOUT 120)

# dsr-floor's ring logic (bench/floor_ring.hpp): pure, checked in every order of the agents' actions.
if(TARGET dsr_floor_ring)
  add_executable(dsr_floor_ring_tests floor_ring_test.cpp)
  target_link_libraries(dsr_floor_ring_tests PRIVATE dsr_floor_ring dsr::core GTest::gtest_main dsr_warnings)
  gtest_discover_tests(dsr_floor_ring_tests DISCOVERY_MODE PRE_TEST
                       PROPERTIES LABELS unit TIMEOUT 60)
endif()

# What the programs derive from their options (node::NodeOptionsFrom), and dsr-agent --ids's
# forked processes (node::RunForked); links the DDS layer, starts no participant.
add_executable(dsr_node_options_tests node_options_test.cpp forked_test.cpp temp_dir.cpp)
target_link_libraries(dsr_node_options_tests PRIVATE dsr::node dsr::support GTest::gtest_main dsr_warnings)
gtest_discover_tests(dsr_node_options_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS unit TIMEOUT 60)

# The one shell of the three roles (node::MachineHost): its lock, the receive threads' hand-off,
# the effects applied in order and the main thread's loop, with a fake machine and a fake DDS edge.
add_executable(dsr_machine_host_tests machine_host_test.cpp)
target_link_libraries(dsr_machine_host_tests PRIVATE dsr::node GTest::gtest_main dsr_warnings)
gtest_discover_tests(dsr_machine_host_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS unit TIMEOUT 60)
