# pytest through the Debian interpreter the module is built for; the examples as tests too,
# drawing with MPLBACKEND=Agg into the build tree.
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy, pytest"
                RESULT_VARIABLE dsr_python_test_deps OUTPUT_QUIET ERROR_QUIET)
if(NOT dsr_python_test_deps EQUAL 0)
  message(STATUS "dsr_consensus tests: skipped, needs python3-numpy python3-pytest")
  return()
endif()

set(dsr_python_env
  PYTHONPATH=${PROJECT_BINARY_DIR}/python
  DSR_SIM=$<TARGET_FILE:dsr-sim>
  PYTHONDONTWRITEBYTECODE=1)

function(dsr_python_test name file)
  add_test(NAME python.${name}
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${file} ${ARGN})
  set_tests_properties(python.${name} PROPERTIES ENVIRONMENT "${dsr_python_env}")
endfunction()

dsr_python_test(simulate test_simulate.py)
set_tests_properties(python.simulate PROPERTIES LABELS unit TIMEOUT 300)
if(DSR_WITH_DDS)
  # Processes over DDS: run.sh leases the DDS domain (launch/lib.sh dsr_lease_domain).
  dsr_python_test(run test_run.py)
  set_tests_properties(python.run PROPERTIES LABELS integration TIMEOUT 600 RESOURCE_LOCK dsr_processes)
endif()

execute_process(COMMAND ${Python3_EXECUTABLE} -c "import matplotlib"
                RESULT_VARIABLE dsr_python_matplotlib OUTPUT_QUIET ERROR_QUIET)
if(NOT dsr_python_matplotlib EQUAL 0)
  message(STATUS "dsr_consensus examples: not tested, needs python3-matplotlib")
  return()
endif()
foreach(example figure3 beta_sweep custom_source)
  add_test(NAME python.example.${example}
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/${example}.py
            --out ${CMAKE_CURRENT_BINARY_DIR}/examples)
  set_tests_properties(python.example.${example} PROPERTIES LABELS unit TIMEOUT 300
    ENVIRONMENT "${dsr_python_env};MPLBACKEND=Agg")
endforeach()
