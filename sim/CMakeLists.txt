add_executable(dsr-sim main.cpp paper.cpp)
target_link_libraries(dsr-sim PRIVATE dsr::cli dsr::core dsr_warnings)
