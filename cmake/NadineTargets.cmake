# Helpers so that every library, test and executable is declared the same way.

set(NADINE_WARNINGS -Wall -Wextra -Wno-unused-parameter)

# While several people build one tree, a folder may name a source that is not written yet. Outside
# strict mode such a source is left out with a warning (and a target with none is skipped), so one
# unfinished folder does not stop everyone else's configure. tools/nadine and CI build strict.
option(NADINE_STRICT "Missing sources are errors" OFF)
function(_nadine_existing_sources out)
  set(_kept "")
  foreach(_src IN LISTS ARGN)
    if(IS_ABSOLUTE "${_src}" OR EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_src}" OR _src MATCHES "^\\$<")
      if(IS_ABSOLUTE "${_src}" AND NOT EXISTS "${_src}" AND NOT _src MATCHES "^${CMAKE_BINARY_DIR}")
        if(NADINE_STRICT)
          message(FATAL_ERROR "missing source ${_src}")
        endif()
        message(WARNING "missing source ${_src}: left out")
        continue()
      endif()
      list(APPEND _kept "${_src}")
    elseif(NADINE_STRICT)
      message(FATAL_ERROR "${CMAKE_CURRENT_SOURCE_DIR}: missing source ${_src}")
    else()
      message(WARNING "${CMAKE_CURRENT_SOURCE_DIR}: missing source ${_src}: left out")
    endif()
  endforeach()
  set(${out} "${_kept}" PARENT_SCOPE)
endfunction()

# The environment every test runs in: loopback-only DDS, the shared data folder.
set(NADINE_TEST_ENV
  "FASTRTPS_DEFAULT_PROFILES_FILE=${NADINE_DDS_CONFIG_DIR}/fastdds_loopback.xml"
  "CYCLONEDDS_URI=file://${NADINE_DDS_CONFIG_DIR}/cyclonedds_loopback.xml"
  "NADINE_SHARED_DIR=${NADINE_SHARED_DIR}"
  "NADINE_SOURCE_DIR=${NADINE_SOURCE_DIR}")

# nadine_library(NAME SOURCES ... [DEPS ...]): a static library with include/ as its public headers.
function(nadine_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  _nadine_existing_sources(ARG_SOURCES ${ARG_SOURCES})
  if(NOT ARG_SOURCES)
    message(WARNING "${name}: no sources yet, target skipped")
    return()
  endif()
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_options(${name} PRIVATE ${NADINE_WARNINGS})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# nadine_executable(NAME SOURCES ... [DEPS ...]): a program installed to bin/.
function(nadine_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  _nadine_existing_sources(ARG_SOURCES ${ARG_SOURCES})
  if(NOT ARG_SOURCES)
    message(WARNING "${name}: no sources yet, target skipped")
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${NADINE_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  install(TARGETS ${name} RUNTIME DESTINATION bin)
endfunction()

# nadine_unit_test(NAME SOURCES ... [DEPS ...] [LABELS ...]): Catch2 cases, each its own ctest test.
# For in-process logic only: no DDS, no network beyond 127.0.0.1 ports chosen by the OS.
function(nadine_unit_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  _nadine_existing_sources(ARG_SOURCES ${ARG_SOURCES})
  if(NOT ARG_SOURCES)
    message(WARNING "${name}: no sources yet, target skipped")
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${NADINE_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} Catch2::Catch2WithMain)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    NADINE_SOURCE_DIR="${NADINE_SOURCE_DIR}" NADINE_SHARED_DIR="${NADINE_SHARED_DIR}"
    NADINE_BINARY_DIR="${CMAKE_BINARY_DIR}")
  catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES ENVIRONMENT "${NADINE_TEST_ENV}"
    LABELS "unit;${ARG_LABELS}" TIMEOUT 120)
endfunction()

# nadine_dds_test(NAME SOURCES ... [DEPS ...]): a test binary that uses DDS. The whole binary is one
# ctest test run inside a private network namespace (tools/netns.sh) with the loopback profiles, so
# parallel tests never see each other and no packet leaves the machine.
function(nadine_dds_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  _nadine_existing_sources(ARG_SOURCES ${ARG_SOURCES})
  if(NOT ARG_SOURCES)
    message(WARNING "${name}: no sources yet, target skipped")
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${NADINE_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} Catch2::Catch2WithMain)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    NADINE_SOURCE_DIR="${NADINE_SOURCE_DIR}" NADINE_SHARED_DIR="${NADINE_SHARED_DIR}"
    NADINE_BINARY_DIR="${CMAKE_BINARY_DIR}")
  # A private domain id per test binary as a second fence (10-100; never the robot's 0).
  get_property(_next GLOBAL PROPERTY NADINE_NEXT_TEST_DOMAIN)
  if(NOT _next)
    set(_next 10)
  endif()
  math(EXPR _after "${_next} + 1")
  set_property(GLOBAL PROPERTY NADINE_NEXT_TEST_DOMAIN ${_after})
  add_test(NAME ${name} COMMAND ${NADINE_SOURCE_DIR}/tools/netns.sh $<TARGET_FILE:${name}>)
  set_tests_properties(${name} PROPERTIES
    ENVIRONMENT "${NADINE_TEST_ENV};NADINE_DOMAIN=${_next};NADINE_BIN_DIR=${CMAKE_BINARY_DIR}/bin"
    LABELS "dds;${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT})
endfunction()

# nadine_dds_test_on_cyclone(NAME): a second ctest of the nadine_dds_test NAME, `NAME_cyclonedds`,
# that runs the same binary with NADINE_DDS_VENDOR=cyclonedds (its own namespace and domain id).
# The first keeps the vendor of the environment (Fast DDS unless NADINE_DDS_VENDOR is exported).
function(nadine_dds_test_on_cyclone name)
  if(NOT TARGET ${name})
    return()
  endif()
  get_property(_next GLOBAL PROPERTY NADINE_NEXT_TEST_DOMAIN)
  math(EXPR _after "${_next} + 1")
  set_property(GLOBAL PROPERTY NADINE_NEXT_TEST_DOMAIN ${_after})
  get_test_property(${name} TIMEOUT _timeout)
  get_test_property(${name} LABELS _labels)
  add_test(NAME ${name}_cyclonedds COMMAND ${NADINE_SOURCE_DIR}/tools/netns.sh $<TARGET_FILE:${name}>)
  set_tests_properties(${name}_cyclonedds PROPERTIES
    ENVIRONMENT "${NADINE_TEST_ENV};NADINE_DOMAIN=${_next};NADINE_BIN_DIR=${CMAKE_BINARY_DIR}/bin;NADINE_DDS_VENDOR=cyclonedds"
    LABELS "${_labels};cyclonedds" TIMEOUT ${_timeout})
endfunction()
