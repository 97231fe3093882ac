# dsr_consensus: the Python module (pybind11), optional: skipped with a message where
# pybind11 or the Python headers are missing. On Debian the interpreter is /usr/bin/python3,
# the one python3-pybind11 and python3-numpy are for (a python3 earlier on PATH may be another).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "dsr_consensus (Python): skipped, needs pybind11-dev python3-pybind11 python3-dev")
  return()
endif()
message(STATUS "dsr_consensus (Python): for ${Python3_EXECUTABLE} (${Python3_VERSION})")

# A shared object links the static libraries: they must be position independent.
set_target_properties(dsr_cli dsr_sweep PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The package in the build tree is build/python/dsr_consensus: PYTHONPATH=build/python.
set(DSR_PYTHON_PACKAGE ${CMAKE_CURRENT_BINARY_DIR}/dsr_consensus)
pybind11_add_module(dsr_python_core MODULE src/module.cpp)
target_link_libraries(dsr_python_core PRIVATE dsr::cli dsr::core dsr::sweep dsr_warnings)
set_target_properties(dsr_python_core PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${DSR_PYTHON_PACKAGE})

set(dsr_python_sources __init__.py _graph.py _options.py _result.py _run.py _sweep.py)
set(dsr_python_copies)
foreach(file IN LISTS dsr_python_sources)
  add_custom_command(OUTPUT ${DSR_PYTHON_PACKAGE}/${file}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/dsr_consensus/${file} ${DSR_PYTHON_PACKAGE}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dsr_consensus/${file})
  list(APPEND dsr_python_copies ${DSR_PYTHON_PACKAGE}/${file})
endforeach()
# Where run() and sweep() find the programs: in the build tree, this build and launch/run.sh.
file(WRITE ${DSR_PYTHON_PACKAGE}/_paths.py
  "# Written by CMake: the build tree's programs.\n"
  "BUILD_DIR = '${PROJECT_BINARY_DIR}'\n"
  "RUN_SCRIPT = '${PROJECT_SOURCE_DIR}/launch/run.sh'\n"
  "BIN_FROM_PACKAGE = None\n")
add_custom_target(dsr_python ALL DEPENDS ${dsr_python_copies})
add_dependencies(dsr_python_core dsr_python)

# Installed: where Debian's python3 looks under /usr, the .deb's prefix (lib/python3/dist-packages);
# under another prefix, PYTHONPATH=PREFIX/lib/python3/dist-packages (docs/python.md).
set(dsr_python_default lib/python3/dist-packages)
set(DSR_PYTHON_INSTALL_DIR ${dsr_python_default} CACHE STRING "Where dsr_consensus is installed, under the prefix")
install(TARGETS dsr_python_core LIBRARY DESTINATION ${DSR_PYTHON_INSTALL_DIR}/dsr_consensus COMPONENT runtime)
list(TRANSFORM dsr_python_sources PREPEND dsr_consensus/)
install(FILES ${dsr_python_sources} DESTINATION ${DSR_PYTHON_INSTALL_DIR}/dsr_consensus COMPONENT runtime)
# The installed copy runs the installed programs: bin/ relative to the package, so any prefix.
file(RELATIVE_PATH dsr_bin_from_package /prefix/${DSR_PYTHON_INSTALL_DIR}/dsr_consensus /prefix/${CMAKE_INSTALL_BINDIR})
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/installed/_paths.py
  "# Written by cmake --install: the installed programs, in bin/ of the prefix.\n"
  "BUILD_DIR = None\n"
  "RUN_SCRIPT = None\n"
  "BIN_FROM_PACKAGE = '${dsr_bin_from_package}'\n")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/installed/_paths.py
        DESTINATION ${DSR_PYTHON_INSTALL_DIR}/dsr_consensus COMPONENT runtime)

if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
