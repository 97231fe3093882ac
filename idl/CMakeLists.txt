# IDL in, library target out: fastddsgen runs at build time, its output is never committed.
set(generated_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(generated
  ${generated_dir}/dsr_messages.h
  ${generated_dir}/dsr_messages.cxx
  ${generated_dir}/dsr_messagesPubSubTypes.h
  ${generated_dir}/dsr_messagesPubSubTypes.cxx)
find_program(FASTDDSGEN fastddsgen REQUIRED)
add_custom_command(
  OUTPUT ${generated}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${generated_dir}
  COMMAND ${FASTDDSGEN} -replace -d ${generated_dir} ${CMAKE_CURRENT_SOURCE_DIR}/dsr_messages.idl
  MAIN_DEPENDENCY ${CMAKE_CURRENT_SOURCE_DIR}/dsr_messages.idl
  COMMENT "fastddsgen dsr_messages.idl"
  VERBATIM)
add_library(dsr_idl STATIC ${generated})
add_library(dsr::idl ALIAS dsr_idl)
# Installed in include/dsr/idl (cmake/install.cmake).
target_include_directories(dsr_idl SYSTEM PUBLIC $<BUILD_INTERFACE:${generated_dir}>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/dsr/idl>)
target_link_libraries(dsr_idl PUBLIC fastrtps fastcdr)
set_target_properties(dsr_idl PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME idl)
