# agent: the SoR-ReAct dialogue manager.
nadine_library(nadine_agent
  SOURCES src/agent_config.cpp src/prompt_builder.cpp src/answer.cpp src/sessions.cpp src/dialogue_manager.cpp
          src/turn_journal.cpp src/turn_writer.cpp src/contextualise_policy.cpp src/speculation.cpp
  DEPS nadine_common nlohmann_json::nlohmann_json
  PRIVATE_DEPS nadine_text)

nadine_unit_test(agent_test
  SOURCES test/dialogue_manager_test.cpp test/answer_test.cpp test/turn_journal_test.cpp
          test/contextualise_policy_test.cpp test/turn_writer_test.cpp test/speculation_test.cpp
  DEPS nadine_agent)

nadine_library(nadine_agent_grpc SOURCES src/grpc_ports.cpp DEPS nadine_agent nadine_rpc nadine_proto)

# The DDS binding, a library of its own so that its test can drive it in process.
add_library(agent_adapter STATIC src/agent_adapter.cpp)
target_include_directories(agent_adapter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(agent_adapter PRIVATE ${NADINE_WARNINGS})
target_link_libraries(agent_adapter PUBLIC nadine_agent nadine_dds PRIVATE nadine_text)
nadine_executable(agent SOURCES main.cpp DEPS agent_adapter nadine_agent_grpc nadine_dds)
nadine_dds_test(agent_dds_test SOURCES test/agent_dds_test.cpp DEPS agent_adapter nadine_text nadine_dds_testing)
nadine_unit_test(agent_grpc_test SOURCES test/grpc_ports_test.cpp DEPS nadine_agent_grpc)
