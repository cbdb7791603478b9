# The libFuzzer entries for the parsers that take outside bytes (README.md). `fuzz_build` builds
# them with clang in <build>/fuzz; each `fuzz_<entry>` then runs one from its seeds for a bounded
# number of runs (fixed seed, time-capped), so the whole step stays within a few minutes of CI.
# The run counts take 5-20 s each on a loaded 2-core machine (about 2 minutes for all, README.md);
# the 20 s cap only bites on a slower one.
set(_fuzz_runs_sse 20000)
set(_fuzz_runs_openai_wire 12000)
set(_fuzz_runs_maestro 150000)
set(_fuzz_runs_dynamixel 150000)
set(_fuzz_runs_framed 150000)
set(_fuzz_runs_mcap 30000)
set(_fuzz_runs_json_lines 30000)
set(_fuzz_runs_config 1500)

add_test(NAME fuzz_build
  COMMAND ${CMAKE_COMMAND} -DFUZZ_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/targets
          -DFUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}/fuzz -P ${CMAKE_CURRENT_SOURCE_DIR}/build_fuzzers.cmake)
set_tests_properties(fuzz_build PROPERTIES FIXTURES_SETUP fuzz_entries TIMEOUT 900 LABELS fuzz)

foreach(entry sse openai_wire maestro dynamixel framed mcap json_lines config)
  add_test(NAME fuzz_${entry}
    COMMAND ${CMAKE_COMMAND} -DFUZZER=${CMAKE_BINARY_DIR}/fuzz/fuzz_${entry}
            -DSEEDS=${CMAKE_CURRENT_SOURCE_DIR}/corpus/${entry} -DWORK=${CMAKE_BINARY_DIR}/fuzz/run/${entry}
            -DRUNS=${_fuzz_runs_${entry}} -DMAX_TIME=20 -DMAX_LEN=65536
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
  set_tests_properties(fuzz_${entry} PROPERTIES FIXTURES_REQUIRED fuzz_entries TIMEOUT 120 LABELS fuzz)
endforeach()
