# nadine-spy: list/echo/hz/record/replay/info/foxglove over Cyclone DDS, with JSON conversions
# generated from the IDL. Recording formats live in libs/recording.
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/cyclone_json.cpp)
add_custom_command(OUTPUT ${_gen}
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/gen_cyclone_json.py ${NADINE_IDL} ${_gen}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen_cyclone_json.py ${NADINE_IDL}
  COMMENT "JSON conversions for the Cyclone types" VERBATIM)

# The Foxglove WebSocket server on websocketpp (Debian's libwebsocketpp-dev over standalone asio,
# libasio-dev). websocketpp 0.8 does not compile as C++20, so this one source is C++17 and sees no
# project header. wss:// is asio's OpenSSL stream (libssl-dev).
find_path(NADINE_WEBSOCKETPP_INCLUDE websocketpp/server.hpp REQUIRED)
find_path(NADINE_ASIO_INCLUDE asio.hpp REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)
nadine_library(nadine_spy_foxglove_server
  SOURCES src/foxglove_server.cpp
  DEPS nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS OpenSSL::SSL OpenSSL::Crypto)
set_target_properties(nadine_spy_foxglove_server PROPERTIES CXX_STANDARD 17)
target_include_directories(nadine_spy_foxglove_server SYSTEM PRIVATE ${NADINE_WEBSOCKETPP_INCLUDE} ${NADINE_ASIO_INCLUDE})

nadine_library(nadine_spy
  SOURCES src/cyclone_bus.cpp src/cyclone_security.cpp src/type_registry.cpp src/foxglove_views.cpp src/mcap_recorder.cpp src/replay.cpp src/rate_meter.cpp ${_gen}
  DEPS nadine_common nadine_topics nadine_keystore nadine_cyclone_security nadine_recording nadine_text nadine_spy_foxglove_server CycloneDDS::ddsc nlohmann_json::nlohmann_json
  # PRIVATE: idlc's nadine.h must never reach a target that also sees fastddsgen's nadine.h.
  PRIVATE_DEPS nadine_dds_cyclone_types)

nadine_executable(nadine-spy SOURCES src/spy_main.cpp DEPS nadine_spy)

nadine_unit_test(spy_rate_meter_test SOURCES test/rate_meter_test.cpp DEPS nadine_spy)
# The real `nadine spy list` against Fast DDS writers: measured rates, not the table's.
nadine_dds_test(spy_list_test SOURCES test/spy_list_test.cpp DEPS nadine_dds nadine_dds_testing TIMEOUT 120)
if(TARGET spy_list_test)
  add_dependencies(spy_list_test nadine-spy)
endif()

# Fast DDS (the services' wrapper) to Cyclone (the spy) and back, for every topic type.
nadine_dds_test(interop_test SOURCES test/interop_test.cpp
  DEPS nadine_spy nadine_dds nadine_dds_testing TIMEOUT 300)

# Readers nobody here wrote: the official MCAP TypeScript reader and a Foxglove WebSocket client
# (npm), installed into the build tree by a set-up test that runs outside the network namespace.
set(NADINE_NPM_PREFIX ${CMAKE_BINARY_DIR}/npm)
add_test(NAME spy_npm_install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/js/install.sh ${NADINE_NPM_PREFIX})
set_tests_properties(spy_npm_install PROPERTIES FIXTURES_SETUP spy_npm LABELS "npm" TIMEOUT 600)
nadine_dds_test(spy_recording_test SOURCES test/spy_recording_test.cpp
  DEPS nadine_spy nadine_recording nadine_security_tool nadine_dds nadine_dds_testing TIMEOUT 300)
if(TARGET spy_recording_test)
  add_dependencies(spy_recording_test nadine-spy)
  set_tests_properties(spy_recording_test PROPERTIES FIXTURES_REQUIRED spy_npm SKIP_RETURN_CODE 77 LABELS "dds;npm")
  set_property(TEST spy_recording_test APPEND PROPERTY ENVIRONMENT "NADINE_NPM_PREFIX=${NADINE_NPM_PREFIX}")
endif()

# nadine-bench-recording (`nadine bench recording`): MCAP vs JSON lines record throughput, one run.
nadine_executable(nadine-bench-recording SOURCES bench/recording_bench.cpp DEPS nadine_spy nadine_recording)
