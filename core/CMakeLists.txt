# The pure mathematics: graph, pinned Laplacian, Lemma 1, the DSR law, profiles, metrics,
# tuning and the reference simulator. Eigen only: no DDS, no I/O beyond files it is handed.
add_library(dsr_core STATIC
  src/custody.cpp
  src/dsr_law.cpp
  src/graph.cpp
  src/inbox.cpp
  src/laplacian.cpp
  src/metrics.cpp
  src/number_format.cpp
  src/partition.cpp
  src/profile.cpp
  src/scenario.cpp
  src/trajectory.cpp
  src/transport_impairment.cpp
  src/tuning.cpp)
add_library(dsr::core ALIAS dsr_core)
target_include_directories(dsr_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dsr_core PUBLIC Eigen3::Eigen PRIVATE dsr_warnings)
set_target_properties(dsr_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
