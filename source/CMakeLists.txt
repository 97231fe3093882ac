add_executable(dsr-source main.cpp source_node.cpp)
target_link_libraries(dsr-source PRIVATE dsr_semaphore_post dsr::node dsr::protocol dsr::core dsr_warnings)
