# actuator-bridge: animation frames → limited joint commands → serial (Maestro, Dynamixel 2.0,
# Nadine framed protocol). nadine_actuator is the logic and the protocol codecs (no DDS).
nadine_library(nadine_actuator
  SOURCES
    src/crc.cpp
    src/maestro_protocol.cpp
    src/dynamixel_protocol.cpp
    src/framed_protocol.cpp
    src/rig_config.cpp
    src/joint_limiter.cpp
    src/motion_supervisor.cpp
    src/controller_bus.cpp
    src/serial_port.cpp
    src/actuator_bridge.cpp
  DEPS nadine_common)

nadine_unit_test(actuator_bridge_test
  SOURCES
    test/protocol_test.cpp
    test/rig_config_test.cpp
    test/joint_limiter_test.cpp
    test/motion_supervisor_test.cpp
  DEPS nadine_actuator)

# Benchmark (not a test): nadine bench actuators. Uses the simulator's pseudo-terminal and devices.
nadine_executable(nadine-bench-actuators SOURCES bench/actuators_bench.cpp DEPS nadine_actuator_sim)
target_compile_definitions(nadine-bench-actuators PRIVATE
  NADINE_RIG_FILE="${NADINE_SOURCE_DIR}/configs/robots/nadine_joints.yaml")

# actuator-sim lives in tools/actuator-sim. Until tools/CMakeLists.txt adds it itself, build it
# from here (same targets); the check switches this off as soon as tools/ names it.
file(READ ${NADINE_SOURCE_DIR}/tools/CMakeLists.txt _nadine_tools_cmake)
if(NOT _nadine_tools_cmake MATCHES "actuator-sim" AND NOT TARGET nadine_actuator_sim)
  add_subdirectory(${NADINE_SOURCE_DIR}/tools/actuator-sim ${CMAKE_BINARY_DIR}/tools/actuator-sim)
endif()

# --- DDS binding (adapter + main); only the adapter includes vendor headers ---
if(TARGET nadine_dds)
  add_library(actuator_bridge_adapter STATIC src/actuator_adapter.cpp)
  target_include_directories(actuator_bridge_adapter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_options(actuator_bridge_adapter PRIVATE ${NADINE_WARNINGS})
  target_link_libraries(actuator_bridge_adapter PUBLIC nadine_actuator nadine_dds)

  nadine_executable(actuator-bridge SOURCES main.cpp DEPS actuator_bridge_adapter)
  target_compile_definitions(actuator-bridge PRIVATE NADINE_SOURCE_DIR="${NADINE_SOURCE_DIR}")

  # The whole path with both executables as child processes (needs actuator-sim built with DDS).
  nadine_dds_test(actuator_dds_test
    SOURCES test/actuator_dds_test.cpp
    DEPS nadine_actuator_sim nadine_dds nadine_dds_testing)
  add_dependencies(actuator_dds_test actuator-bridge actuator-sim)
endif()
