# agent: the SoR-ReAct dialogue manager.
nadine_library(nadine_agent
  SOURCES src/agent_config.cpp src/prompt_builder.cpp src/answer.cpp src/sessions.cpp src/dialogue_manager.cpp
  DEPS nadine_common nlohmann_json::nlohmann_json)

nadine_unit_test(agent_test
  SOURCES test/dialogue_manager_test.cpp test/answer_test.cpp
  DEPS nadine_agent)

nadine_library(nadine_agent_grpc SOURCES src/grpc_ports.cpp DEPS nadine_agent nadine_rpc nadine_proto)
nadine_executable(agent SOURCES src/main.cpp src/agent_adapter.cpp DEPS nadine_agent nadine_agent_grpc nadine_dds)
nadine_unit_test(agent_grpc_test SOURCES test/grpc_ports_test.cpp DEPS nadine_agent_grpc)
