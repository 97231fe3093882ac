add_executable(dsr-sim main.cpp paper.cpp sweep_command.cpp)
target_link_libraries(dsr-sim PRIVATE dsr::cli dsr::core dsr::sweep dsr::support dsr_warnings)
