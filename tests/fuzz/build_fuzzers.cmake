# ctest `fuzz_build`: configures tests/fuzz/targets with clang into FUZZ_BUILD_DIR (once) and
# builds it (incremental, ccache). cmake -DFUZZ_SOURCE_DIR=... -DFUZZ_BUILD_DIR=... -P build_fuzzers.cmake
find_program(CLANGXX NAMES clang++ clang++-14)
if(NOT CLANGXX)
  message(FATAL_ERROR "clang++ is not installed (tools/packages.txt lists clang and libclang-rt-14-dev)")
endif()
if(NOT EXISTS ${FUZZ_BUILD_DIR}/CMakeCache.txt)
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${FUZZ_SOURCE_DIR} -B ${FUZZ_BUILD_DIR}
                          -DCMAKE_CXX_COMPILER=${CLANGXX} -DCMAKE_BUILD_TYPE=None
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "configuring the fuzz entries failed (${rc})")
  endif()
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${FUZZ_BUILD_DIR} -j 2 RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the fuzz entries failed (${rc})")
endif()
