# Options shared by every program: the scenario, --config INI files, one-line errors.
add_library(dsr_cli STATIC src/options.cpp)
add_library(dsr::cli ALIAS dsr_cli)
target_include_directories(dsr_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dsr_cli PUBLIC dsr::core Boost::program_options PRIVATE dsr_warnings)
