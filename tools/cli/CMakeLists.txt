# The `nadine` CLI: up (supervisor), status, chat, say, check-config, and dispatch to nadine-* programs.
nadine_library(nadine_supervisor SOURCES src/supervisor.cpp)
nadine_library(nadine_launch_plan SOURCES src/launch_plan.cpp DEPS nadine_common)
# The whole-file config check: every section through its service's reader (tools may link services).
nadine_library(nadine_config_check SOURCES src/config_check.cpp
  DEPS nadine_launch_plan nadine_actuator nadine_affect nadine_agent nadine_animation nadine_asr nadine_dashboard
       nadine_llm nadine_memory nadine_sensor_gateway nadine_tools nadine_vision nadine_topics)
nadine_executable(nadine-check-config SOURCES src/check_config_main.cpp DEPS nadine_config_check)
nadine_executable(nadine SOURCES src/main.cpp src/commands.cpp src/agent_link_adapter.cpp src/mesh_lock.cpp
  DEPS nadine_supervisor nadine_launch_plan nadine_dds)
target_include_directories(nadine PRIVATE include)
nadine_unit_test(supervisor_test SOURCES test/supervisor_test.cpp DEPS nadine_supervisor)
nadine_unit_test(config_check_test SOURCES test/config_check_test.cpp DEPS nadine_config_check)
# The CLI and the services as a user runs them (issue 19): children of the test, each binary in its
# own network namespace.
nadine_dds_test(cli_args_test SOURCES test/cli_args_test.cpp TIMEOUT 240 LABELS cli)
nadine_dds_test(cli_mesh_test SOURCES test/cli_mesh_test.cpp TIMEOUT 420 LABELS "cli;system")
# The programs the tests run, built by their own folders (some configured after this one: the
# check runs once every folder is read; a program that is not configured is left out).
function(_nadine_cli_test_programs)
  foreach(_t cli_args_test cli_mesh_test)
    if(NOT TARGET ${_t})
      continue()
    endif()
    add_dependencies(${_t} nadine nadine-check-config)
    foreach(_p agent affect-engine memory-store dashboard llm-gateway tool-hub actuator-bridge sensor-gateway vision
               animation-engine asr-bridge actuator-sim nadine-memory nadine-llm nadine-tools nadine-affect
               nadine-security nadine-demo nadine-bench-dds nadine-bench-agent)
      if(TARGET ${_p})
        add_dependencies(${_t} ${_p})
      endif()
    endforeach()
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL _nadine_cli_test_programs)
