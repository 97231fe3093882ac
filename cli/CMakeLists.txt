# Options shared by every program: one table per group of options (the scenario, the
# distributed run, each program's own), --config INI files, one-line errors. It produces plain
# values (core's ScenarioOptions, config::RunSettings, each program's struct): it includes no
# header of the DDS or node layers, so dsr-sim builds without Fast DDS.
add_library(dsr_cli STATIC src/options.cpp src/program_options.cpp src/run_options.cpp src/scenario_options.cpp)
add_library(dsr::cli ALIAS dsr_cli)
target_include_directories(dsr_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dsr_cli PUBLIC dsr::core dsr::config Boost::program_options PRIVATE dsr_warnings)
