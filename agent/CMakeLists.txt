add_executable(dsr-agent main.cpp agent_node.cpp agent_clock.cpp)
target_link_libraries(dsr-agent PRIVATE dsr_semaphore_post dsr::node dsr::core dsr_warnings)
