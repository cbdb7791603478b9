# actuator-bridge: animation frames → limited joint commands → serial (Maestro, Dynamixel 2.0,
# Nadine framed protocol). nadine_actuator is the logic (no DDS); the wire protocols and the rig
# come from libs/servo_protocols. Tests with the simulator live in tests/actuators.
nadine_library(nadine_actuator
  SOURCES
    src/bridge_config.cpp
    src/joint_limiter.cpp
    src/motion_supervisor.cpp
    src/controller_bus.cpp
    src/serial_port.cpp
    src/actuator_bridge.cpp
  DEPS nadine_servo_protocols nadine_realtime nadine_common)

nadine_unit_test(actuator_bridge_test
  SOURCES
    test/bridge_config_test.cpp
    test/controller_bus_test.cpp
    test/joint_limiter_test.cpp
    test/motion_supervisor_test.cpp
  DEPS nadine_actuator)

# --- DDS binding (adapter + main); only the adapter includes vendor headers ---
if(TARGET nadine_dds)
  add_library(actuator_bridge_adapter STATIC src/actuator_adapter.cpp)
  target_include_directories(actuator_bridge_adapter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_options(actuator_bridge_adapter PRIVATE ${NADINE_WARNINGS})
  target_link_libraries(actuator_bridge_adapter PUBLIC nadine_actuator nadine_dds)

  nadine_executable(actuator-bridge SOURCES main.cpp DEPS actuator_bridge_adapter)
  target_compile_definitions(actuator-bridge PRIVATE NADINE_SOURCE_DIR="${NADINE_SOURCE_DIR}")
endif()
