# actuator-sim: the swap-in robot on pseudo-terminals (Maestro, DYNAMIXEL 2.0, Nadine framed
# protocol), rate-limited first-order servos, recorded trajectories. See README.md.
nadine_library(nadine_actuator_sim
  SOURCES
    src/servo_model.cpp
    src/pseudo_terminal.cpp
    src/half_duplex_wire.cpp
    src/simulated_controller.cpp
    src/actuator_simulator.cpp
  DEPS nadine_servo_protocols)

if(TARGET nadine_dds)
  # Publishes the simulated joint state on DDS (sim/actuator_state).
  nadine_executable(actuator-sim SOURCES src/main.cpp src/sim_state_publisher.cpp DEPS nadine_actuator_sim nadine_dds)
  target_compile_definitions(actuator-sim PRIVATE NADINE_SIM_WITH_DDS=1)
else()
  nadine_executable(actuator-sim SOURCES src/main.cpp DEPS nadine_actuator_sim)
endif()

nadine_unit_test(actuator_sim_test
  SOURCES
    test/servo_model_test.cpp
    test/simulated_controller_test.cpp
  DEPS nadine_actuator_sim)
# The default rig is found in the source tree when neither the current folder nor the robot
# config's repository has it.
target_compile_definitions(actuator-sim PRIVATE NADINE_SOURCE_DIR="${NADINE_SOURCE_DIR}")
