#pragma once
// The `llm:` section of the config (services/llm-gateway/config.yaml). Keys are read with range
// checks; unknown keys are rejected. API keys are never config: they come from the environment.
#include <cstdint>
#include <functional>
#include <string>

#include "nadine/common/config.h"
#include "nadine/llm/reflex_backend.h"

namespace nadine::llm {

struct OpenAiConfig {
  std::string base_url;  // "" = NADINE_LLM_URL, else https://api.openai.com when a key is set
  std::string api = "chat_completions";  // chat_completions (/v1/chat/completions) | ollama (/api/chat)
  std::string model = "gpt-4o-mini";
  std::string embedding_model = "text-embedding-3-small";
  std::string max_tokens_param = "auto";  // auto | max_tokens | max_completion_tokens
  int default_max_tokens = 512;           // when the request sets none; 0 = send none
  bool send_tool_choice = true;           // false for Ollama, which ignores it
  bool send_parallel_tool_calls = true;   // send "parallel_tool_calls": false with tools
  bool single_system_message = false;     // join system messages (templates that take one)
  bool schema_with_tools = true;          // send response_format together with tools
  bool include_usage = true;              // stream_options.include_usage
  int connect_timeout_ms = 2000;
  int first_token_timeout_ms = 10000;
  int idle_timeout_ms = 30000;
  int total_timeout_ms = 60000;
  int call_budget_ms = 20000;             // retries and their waits must fit in this
  int max_retries = 2;
  int retry_initial_delay_ms = 500;
  int retry_max_delay_ms = 8000;
  int unusable_cooldown_ms = 60000;       // after insufficient_quota / 401: skip the backend this long
  std::uint32_t jitter_seed = 1;
  std::string api_key;                    // filled from the environment only
};

struct LlmConfig {
  std::string backend = "auto";  // auto | openai | reflex
  std::string listen = "127.0.0.1:50051";
  bool fallback_to_reflex = true;  // answer from the reflex brain when the LLM is unavailable
  OpenAiConfig openai;
  ReflexConfig reflex;
};

// Reads the `llm` section (pass root.child("llm")); throws nadine::ConfigError.
LlmConfig read_llm_config(ConfigNode node);

using EnvLookup = std::function<const char*(const char*)>;
EnvLookup process_environment();

// Applies NADINE_LLM_URL, NADINE_LLM_KEY / OPENAI_API_KEY and NADINE_LLM_MODEL, registers the key
// as a log secret, and resolves `auto`: "openai" when a URL or a key is set, else "reflex".
void apply_environment(LlmConfig& config, const EnvLookup& env);

}  // namespace nadine::llm
