# The run protocol as pure machines, one per role (agent, source, monitor): events in, effects
# out, time passed in. No DDS, no threads, no clock: the node/ adapters drive them.
add_library(dsr_protocol STATIC
  src/control.cpp
  src/messages.cpp
  src/record_batcher.cpp
  src/watches.cpp)
add_library(dsr::protocol ALIAS dsr_protocol)
target_include_directories(dsr_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dsr_protocol PUBLIC dsr::core PRIVATE dsr_warnings)
# The source's machine, and the control topics' bookkeeping (dds::RunControl is its shell).
target_sources(dsr_protocol PRIVATE
  src/control_book.cpp
  src/source_machine.cpp
  src/source_supervision.cpp)
