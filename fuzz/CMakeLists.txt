# libFuzzer targets, one per parser (DSR_FUZZ=ON, clang; the top CMakeLists instruments every
# target for coverage, ASan and UBSan). fuzz/run.sh builds and runs them on fuzz/corpus/<target>.
add_library(dsr_fuzz_support INTERFACE)
target_include_directories(dsr_fuzz_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_options(dsr_fuzz_support INTERFACE -fsanitize=fuzzer)

function(dsr_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} dsr_fuzz_support dsr_warnings)
endfunction()

dsr_add_fuzzer(graph_file_fuzz dsr::core)
dsr_add_fuzzer(graph_spec_fuzz dsr::core)
dsr_add_fuzzer(profile_csv_fuzz dsr::core)
dsr_add_fuzzer(trajectory_csv_fuzz dsr::core)
dsr_add_fuzzer(config_ini_fuzz dsr::cli)
dsr_add_fuzzer(impair_spec_fuzz dsr::core)
dsr_add_fuzzer(staleness_json_fuzz dsr::core)
dsr_add_fuzzer(beta_schedule_fuzz dsr::core)
