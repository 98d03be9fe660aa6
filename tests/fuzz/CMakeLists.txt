# libFuzzer targets (clang only: cmake --preset fuzz). Seed corpora in tests/fuzz/corpus/<target>/.
#   build-fuzz/bin/fuzz_mcap -max_total_time=60 tests/fuzz/corpus/mcap
function(saegt_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARGN})
endfunction()
saegt_fuzzer(fuzz_mcap saegt_mcap)
saegt_fuzzer(fuzz_certificate saegt_transport saegt_mission)
saegt_fuzzer(fuzz_region_delta saegt_transport saegt_mission)
saegt_fuzzer(fuzz_scenario saegt_scenario)
saegt_fuzzer(fuzz_replay saegt_cli_lib)
saegt_fuzzer(fuzz_profile saegt_transport)
