# The benchmark: dsr-bench runs the distributed scenarios and prints one table;
# dsr-pingpong measures the machine's one-hop floor in the same run. See bench/run.sh.
add_executable(dsr-pingpong pingpong.cpp)
target_link_libraries(dsr-pingpong PRIVATE dsr_semaphore_post dsr::node dsr_warnings)

# dsr-clock-floor: how often one real-time clock thread alone wakes late on this machine.
add_executable(dsr-clock-floor clock_floor.cpp)
target_link_libraries(dsr-clock-floor PRIVATE dsr::node dsr_warnings)

# dsr-floor: the same lockstep without middleware (shared memory and futexes), the floor of the
# lockstep rows. Its ring logic is pure, a library of its own for the unit tests.
add_library(dsr_floor_ring STATIC floor_ring.cpp)
target_include_directories(dsr_floor_ring PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dsr_floor_ring PRIVATE dsr_warnings)
add_executable(dsr-floor floor.cpp)
target_link_libraries(dsr-floor PRIVATE dsr_floor_ring dsr::cli dsr::support dsr_warnings)

add_executable(dsr-bench bench_main.cpp bench.cpp table.cpp)
target_link_libraries(dsr-bench PRIVATE dsr::support dsr::cli dsr_warnings)
# Fast DDS's headers only, for --version (dsr/dds/version.hpp): dsr-bench does not link it.
target_include_directories(dsr-bench PRIVATE ${PROJECT_SOURCE_DIR}/dds/include)
target_include_directories(dsr-bench SYSTEM PRIVATE $<TARGET_PROPERTY:fastrtps,INTERFACE_INCLUDE_DIRECTORIES>)
add_dependencies(dsr-bench dsr-agent dsr-source dsr-monitor dsr-sim dsr-pingpong dsr-clock-floor dsr-floor)
# dsr-bench runs the programs beside it (bench.cpp, Beside): installed, all are in bin/; here they
# are linked into bench/ after each build. With CMAKE_RUNTIME_OUTPUT_DIRECTORY they are there already.
set(beside $<TARGET_FILE_DIR:dsr-bench>)
add_custom_command(TARGET dsr-bench POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E create_symlink ${PROJECT_SOURCE_DIR}/security/make-security.sh ${beside}/dsr-make-security
  VERBATIM)
if(NOT CMAKE_RUNTIME_OUTPUT_DIRECTORY)
  foreach(program dsr-agent dsr-source dsr-monitor dsr-sim)
    add_custom_command(TARGET dsr-bench POST_BUILD
      COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:${program}> ${beside}/${program}
      VERBATIM)
  endforeach()
endif()
