# llm-gateway: serves nadine.llm.v1.Llm (Chat, Embed) over an OpenAI-compatible backend or the
# offline reflex brain. Logic in nadine_llm (no gRPC), the gRPC adapter in nadine_llm_grpc.

nadine_library(nadine_llm
  SOURCES
    src/sse_parser.cpp
    src/openai_wire.cpp
    src/retry_policy.cpp
    src/backend_stats.cpp
    src/openai_backend.cpp
    src/reflex_backend.cpp
    src/reflex/text.cpp
    src/reflex/question_type.cpp
    src/reflex/answer_selection.cpp
    src/reflex/person_facts.cpp
    src/reflex/small_talk.cpp
    src/reflex/tool_replies.cpp
    src/llm_config.cpp
    src/backend_factory.cpp
  DEPS nadine_common nadine_http
  PRIVATE_DEPS nadine_text nlohmann_json::nlohmann_json)

nadine_unit_test(llm_gateway_test
  SOURCES
    test/sse_parser_test.cpp
    test/openai_wire_test.cpp
    test/retry_policy_test.cpp
    test/openai_backend_test.cpp
    test/reflex_backend_test.cpp
    test/question_type_test.cpp
    test/answer_selection_test.cpp
    test/person_facts_test.cpp
    test/small_talk_test.cpp
    test/llm_config_test.cpp
  DEPS nadine_llm nadine_text nadine_scripted_llm nlohmann_json::nlohmann_json)

# gRPC adapter (nadine.llm.v1.Llm) and the programs.
nadine_library(nadine_llm_grpc
  SOURCES src/llm_service_adapter.cpp
  DEPS nadine_llm nadine_rpc nadine_proto gRPC::grpc++)

nadine_executable(llm-gateway
  SOURCES main.cpp
  DEPS nadine_llm_grpc nadine_llm nadine_dds nadine_common)

nadine_executable(nadine-llm
  SOURCES cli/nadine_llm_main.cpp
  DEPS nadine_llm_grpc nadine_llm nadine_rpc nadine_common)

nadine_executable(nadine-bench-llm
  SOURCES bench/bench_llm_main.cpp
  DEPS nadine_llm_grpc nadine_llm nadine_scripted_llm nadine_common)

nadine_unit_test(llm_gateway_grpc_test
  SOURCES test/llm_service_adapter_test.cpp
  DEPS nadine_llm_grpc nadine_llm nadine_scripted_llm)
