# Parameter sweeps: lists of values, the grid of points, each simulated and measured, the CSV,
# the growth fits and the figure's gnuplot text. Pure, like the core it links.
add_library(dsr_sweep STATIC src/fit.cpp src/plot.cpp src/sweep.cpp)
add_library(dsr::sweep ALIAS dsr_sweep)
target_include_directories(dsr_sweep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dsr_sweep PUBLIC dsr::core PRIVATE dsr_warnings)
