# nadine-spy: list/echo/hz/record/replay over Cyclone DDS, with JSON conversions generated from the IDL.
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/cyclone_json.cpp)
add_custom_command(OUTPUT ${_gen}
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/gen_cyclone_json.py ${NADINE_IDL} ${_gen}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen_cyclone_json.py ${NADINE_IDL}
  COMMENT "JSON conversions for the Cyclone types" VERBATIM)

nadine_library(nadine_spy
  SOURCES src/cyclone_bus.cpp src/type_registry.cpp src/recording.cpp ${_gen}
  DEPS nadine_common nadine_topics CycloneDDS::ddsc nlohmann_json::nlohmann_json
  # PRIVATE: idlc's nadine.h must never reach a target that also sees fastddsgen's nadine.h.
  PRIVATE_DEPS nadine_dds_cyclone_types)

nadine_executable(nadine-spy SOURCES src/spy_main.cpp DEPS nadine_spy)

# Fast DDS (the services' wrapper) to Cyclone (the spy) and back, for every topic type.
nadine_dds_test(interop_test SOURCES test/interop_test.cpp
  DEPS nadine_spy nadine_dds nadine_dds_testing TIMEOUT 300)
