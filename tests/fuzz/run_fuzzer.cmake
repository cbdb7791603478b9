# ctest `fuzz_<entry>`: runs one libFuzzer entry from its seed corpus (in the tree) for a fixed
# number of runs with a fixed seed, capped in time, into a fresh scratch corpus in the build tree
# (so the source tree is never written and every run starts from the same seeds). A crash, a
# sanitizer report or a violated property fails the test; the input is saved in ARTIFACTS and can
# be replayed with `<build>/fuzz/fuzz_<entry> <file>`.
#   cmake -DFUZZER=... -DSEEDS=... -DWORK=... -DRUNS=... -DMAX_TIME=... -DMAX_LEN=... -P run_fuzzer.cmake
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/corpus ${WORK}/artifacts)
execute_process(COMMAND ${FUZZER} -seed=1 -runs=${RUNS} -max_total_time=${MAX_TIME} -max_len=${MAX_LEN}
                        -rss_limit_mb=1536 -malloc_limit_mb=512 -timeout=10 -print_final_stats=1
                        -artifact_prefix=${WORK}/artifacts/ ${WORK}/corpus ${SEEDS}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  file(GLOB found ${WORK}/artifacts/*)
  message(FATAL_ERROR "${FUZZER} failed (${rc}); input saved: ${found}")
endif()
