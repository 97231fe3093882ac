# The pure mathematics: graph, pinned Laplacian, Lemma 1, the DSR law, profiles, metrics,
# tuning and the reference simulator. Eigen only: no DDS, no I/O beyond files it is handed.
add_library(dsr_core STATIC
  src/adaptive_beta.cpp
  src/custody.cpp
  src/delivery.cpp
  src/dsr_law.cpp
  src/fit.cpp
  src/graph.cpp
  src/graph_generators.cpp
  src/inbox.cpp
  src/laplacian.cpp
  src/measured_delay.cpp
  src/metrics.cpp
  src/number_format.cpp
  src/partition.cpp
  src/profile.cpp
  src/scenario.cpp
  src/spectrum_cache.cpp
  src/swarm_metrics.cpp
  src/trajectory.cpp
  src/transport_impairment.cpp
  src/tuning.cpp
  src/vector_scenario.cpp)
add_library(dsr::core ALIAS dsr_core)
add_library(DsrConsensus::core ALIAS dsr_core)  # the name find_package(DsrConsensus) gives
# dsr/core/version.hpp: the project's version, for --version and for users of the package.
configure_file(include/dsr/core/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/dsr/core/version.hpp @ONLY)
target_include_directories(dsr_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dsr_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:dsr_warnings>)
set_target_properties(dsr_core PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME core)
