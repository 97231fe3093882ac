# The project's mutex and condition variable, annotated for Clang's thread-safety analysis.
add_library(dsr_sync STATIC src/mutex.cpp)
add_library(dsr::sync ALIAS dsr_sync)
target_include_directories(dsr_sync PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_package(Threads REQUIRED)
target_link_libraries(dsr_sync PUBLIC Threads::Threads PRIVATE $<BUILD_INTERFACE:dsr_warnings>)
set_target_properties(dsr_sync PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME sync)
