# Child processes (the one spawn and the one fork), /proc inspection and DDS domain leases, shared by
# the programs that fork (dsr-agent --ids, dsr-floor), the multi-process tests and the
# benchmark. No DDS: the unit tests of the domain lease link it too.
add_library(dsr_support STATIC src/domain_lease.cpp src/fork.cpp src/processes.cpp)
add_library(dsr::support ALIAS dsr_support)
target_include_directories(dsr_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dsr_support PRIVATE dsr_warnings)
