# The libFuzzer entries, a project of their own: built with clang and
# -fsanitize=fuzzer,address,undefined (the main build is gcc, which has no libFuzzer). Configured
# and built into <build>/fuzz by the ctest `fuzz_build` (../build_fuzzers.cmake); each entry
# compiles the parser's own sources, so what is fuzzed is what ships.
cmake_minimum_required(VERSION 3.25)
project(nadine_fuzz CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz entries need clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()
get_filename_component(NADINE_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../../.. ABSOLUTE)
set(S ${NADINE_SOURCE_DIR})

find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)

# Instrumented code: everything of ours. The sanitizers stop at the first finding so that libFuzzer
# saves the input. Debian's system libraries (yaml-cpp, zstd, lz4) are linked uninstrumented.
set(FUZZ_FLAGS -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all)
add_library(fuzz_code STATIC
  ${S}/common/src/result.cpp
  ${S}/common/src/config.cpp
  ${S}/common/src/robot_config.cpp
  ${S}/libs/text/src/utf8.cpp
  ${S}/services/llm-gateway/src/sse_parser.cpp
  ${S}/services/llm-gateway/src/openai_wire.cpp
  ${S}/libs/servo_protocols/src/crc.cpp
  ${S}/libs/servo_protocols/src/maestro_protocol.cpp
  ${S}/libs/servo_protocols/src/dynamixel_protocol.cpp
  ${S}/libs/servo_protocols/src/framed_protocol.cpp
  ${S}/libs/servo_protocols/src/rig_config.cpp
  ${S}/libs/recording/src/mcap_reader.cpp
  ${S}/libs/recording/src/mcap_writer.cpp
  ${S}/libs/recording/src/json_lines.cpp)
target_include_directories(fuzz_code PUBLIC
  ${S}/common/include ${S}/libs/text/include ${S}/services/llm-gateway/include
  ${S}/libs/servo_protocols/include ${S}/libs/recording/include)
target_compile_definitions(fuzz_code PRIVATE NADINE_SOURCE_DIR="${S}" PUBLIC NADINE_VERSION="fuzz")
target_compile_options(fuzz_code PUBLIC ${FUZZ_FLAGS} PRIVATE -fsanitize=fuzzer-no-link)
target_link_libraries(fuzz_code PUBLIC yaml-cpp nlohmann_json::nlohmann_json PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB)
target_link_options(fuzz_code PUBLIC -fsanitize=fuzzer,address,undefined)

foreach(entry sse openai_wire maestro dynamixel framed mcap json_lines config)
  add_executable(fuzz_${entry} fuzz_${entry}.cpp)
  target_compile_options(fuzz_${entry} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${entry} PRIVATE fuzz_code)
endforeach()
