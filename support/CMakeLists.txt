# Child processes and /proc inspection, shared by the integration tests and the benchmark.
add_library(dsr_support STATIC src/processes.cpp)
add_library(dsr::support ALIAS dsr_support)
target_include_directories(dsr_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dsr_support PRIVATE dsr_warnings)
