# The benchmark: dsr-bench runs the distributed scenarios and prints one table;
# dsr-pingpong measures the machine's one-hop floor in the same run. See bench/run.sh.
add_executable(dsr-pingpong pingpong.cpp)
target_link_libraries(dsr-pingpong PRIVATE dsr::node dsr_warnings)

# dsr-clock-floor: how often one real-time clock thread alone wakes late on this machine.
add_executable(dsr-clock-floor clock_floor.cpp)
target_link_libraries(dsr-clock-floor PRIVATE dsr::node dsr_warnings)

add_executable(dsr-bench bench_main.cpp bench.cpp table.cpp)
target_link_libraries(dsr-bench PRIVATE dsr::support dsr::cli dsr_warnings)
target_compile_definitions(dsr-bench PRIVATE
  DSR_AGENT="$<TARGET_FILE:dsr-agent>"
  DSR_SOURCE="$<TARGET_FILE:dsr-source>"
  DSR_MONITOR="$<TARGET_FILE:dsr-monitor>"
  DSR_SIM="$<TARGET_FILE:dsr-sim>"
  DSR_PINGPONG="$<TARGET_FILE:dsr-pingpong>"
  DSR_CLOCK_FLOOR="$<TARGET_FILE:dsr-clock-floor>"
  DSR_MAKE_SECURITY="${PROJECT_SOURCE_DIR}/security/make-security.sh")
add_dependencies(dsr-bench dsr-agent dsr-source dsr-monitor dsr-sim dsr-pingpong dsr-clock-floor)
