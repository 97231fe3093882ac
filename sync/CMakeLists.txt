# The project's mutex and condition variable, annotated for Clang's thread-safety analysis.
add_library(dsr_sync STATIC src/mutex.cpp)
add_library(dsr::sync ALIAS dsr_sync)
target_include_directories(dsr_sync PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_package(Threads REQUIRED)
target_link_libraries(dsr_sync PUBLIC Threads::Threads PRIVATE $<BUILD_INTERFACE:dsr_warnings>)
set_target_properties(dsr_sync PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME sync)

# sem_post for the programs that run Fast DDS (dsr/sync/semaphore_post.hpp): an object linked into
# each of them, so that their every library's sem_post is this one.
add_library(dsr_semaphore_post OBJECT src/semaphore_post.cpp)
target_include_directories(dsr_semaphore_post PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(dsr_semaphore_post PUBLIC ${CMAKE_DL_LIBS} PRIVATE $<BUILD_INTERFACE:dsr_warnings>)
# Exported even where no library on the link line calls it, as one loaded later may.
target_link_options(dsr_semaphore_post INTERFACE "LINKER:--export-dynamic-symbol=sem_post")
