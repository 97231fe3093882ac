# The install and the Debian package, made from this build tree as a user would (docs/install.md).
# Both need every installed target built: scripts/test.sh builds them all before ctest.

# cmake --install into a temporary prefix; examples/ built against it; a 3x3 network of the
# installed programs bit-identical to the installed dsr-sim.
add_test(NAME integration.install_prefix
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_VERSION})
set_tests_properties(integration.install_prefix PROPERTIES
  LABELS integration TIMEOUT 300 RESOURCE_LOCK dsr_processes)

# cpack -G DEB: the two packages' contents and dependencies, unpacked and run from a scratch root.
add_test(NAME integration.debian_package
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_VERSION})
set_tests_properties(integration.debian_package PROPERTIES LABELS integration TIMEOUT 300)
