add_executable(dsr-monitor main.cpp monitor_node.cpp)
target_link_libraries(dsr-monitor PRIVATE dsr_semaphore_post dsr::node dsr::protocol dsr::core dsr_warnings)
