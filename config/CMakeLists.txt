# The plain settings of a distributed run: the enums and typed values the command-line table
# (dsr::cli) produces and the DDS and node layers consume. Headers only, core only: cli, dds and
# node all depend on it, and it on none of them.
add_library(dsr_config INTERFACE)
add_library(dsr::config ALIAS dsr_config)
add_library(DsrConsensus::config ALIAS dsr_config)
target_include_directories(dsr_config INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dsr_config INTERFACE dsr::core)
set_target_properties(dsr_config PROPERTIES EXPORT_NAME config)
