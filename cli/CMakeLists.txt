# Options shared by every program: the scenario, the distributed-run option table, --config INI
# files, one-line errors.
add_library(dsr_cli STATIC src/options.cpp src/run_options.cpp)
add_library(dsr::cli ALIAS dsr_cli)
# The table names the option types of the DDS and node layers: their headers dds_options.hpp and
# node_options.hpp are plain data, so dsr-sim builds without Fast DDS.
target_include_directories(dsr_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           ${PROJECT_SOURCE_DIR}/dds/include ${PROJECT_SOURCE_DIR}/node/include)
target_link_libraries(dsr_cli PUBLIC dsr::core Boost::program_options PRIVATE dsr_warnings)
