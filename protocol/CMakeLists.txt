# The run protocol as pure machines, one per role (agent, source, monitor), and the control
# topics' bookkeeping (dds::RunControl is its shell): events in, effects out, time passed in.
# No DDS, no threads, no clock: the DDS programs drive them.
add_library(dsr_protocol STATIC
  src/agent_machine.cpp
  src/beta_control.cpp
  src/agent_stepping.cpp
  src/agent_supervision.cpp
  src/control.cpp
  src/control_book.cpp
  src/drop_ledger.cpp
  src/messages.cpp
  src/monitor_machine.cpp
  src/monitor_record.cpp
  src/monitor_summary.cpp
  src/participant_ids.cpp
  src/record_batcher.cpp
  src/source_machine.cpp
  src/source_supervision.cpp
  src/staleness.cpp
  src/watches.cpp)
add_library(dsr::protocol ALIAS dsr_protocol)
target_include_directories(dsr_protocol PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dsr_protocol PUBLIC dsr::core PRIVATE $<BUILD_INTERFACE:dsr_warnings>)
set_target_properties(dsr_protocol PROPERTIES EXPORT_NAME protocol)
