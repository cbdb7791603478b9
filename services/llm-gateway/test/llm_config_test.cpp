#include "nadine/llm/llm_config.h"

#include <catch2/catch.hpp>

#include <map>

#include "nadine/common/log.h"

using namespace nadine::llm;

namespace {

EnvLookup fake_env(std::map<std::string, std::string> vars) {
  auto shared = std::make_shared<std::map<std::string, std::string>>(std::move(vars));
  return [shared](const char* name) -> const char* {
    const auto it = shared->find(name);
    return it == shared->end() ? nullptr : it->second.c_str();
  };
}

}  // namespace

TEST_CASE("the shipped config.yaml reads with every key known") {
  auto root = nadine::ConfigNode::load_file(std::string(NADINE_SOURCE_DIR) + "/services/llm-gateway/config.yaml", false);
  const LlmConfig config = read_llm_config(root.child("llm"));
  CHECK(config.backend == "auto");
  CHECK(config.listen == "127.0.0.1:50051");
  CHECK(config.openai.max_retries == 2);
  CHECK(config.openai.connect_timeout_ms == 2000);
  CHECK(config.openai.first_token_timeout_ms == 10000);
}

TEST_CASE("auto picks reflex with no environment and openai with a URL or a key") {
  LlmConfig offline;
  apply_environment(offline, fake_env({}));
  CHECK(offline.backend == "reflex");

  LlmConfig local;
  apply_environment(local, fake_env({{"NADINE_LLM_URL", "http://127.0.0.1:11434"}}));
  CHECK(local.backend == "openai");
  CHECK(local.openai.base_url == "http://127.0.0.1:11434");
  CHECK(local.openai.api_key.empty());

  LlmConfig cloud;
  apply_environment(cloud, fake_env({{"OPENAI_API_KEY", "sk-test-123"}}));
  CHECK(cloud.backend == "openai");
  CHECK(cloud.openai.base_url == "https://api.openai.com");
  CHECK(cloud.openai.api_key == "sk-test-123");
  CHECK(nadine::log::mask_secrets("key sk-test-123 here") == "key *** here");

  LlmConfig forced;
  forced.backend = "reflex";
  apply_environment(forced, fake_env({{"OPENAI_API_KEY", "sk-x"}}));
  CHECK(forced.backend == "reflex");

  LlmConfig nadine_key;
  apply_environment(nadine_key, fake_env({{"NADINE_LLM_KEY", "nk-1"}, {"OPENAI_API_KEY", "sk-2"}}));
  CHECK(nadine_key.openai.api_key == "nk-1");
}

TEST_CASE("bad config names the key: unknown keys, ranges, choices, a key in the file") {
  auto read = [](const std::string& yaml) { return read_llm_config(nadine::ConfigNode::parse(yaml).child("llm")); };
  CHECK_THROWS_WITH(read("llm:\n  backend: gpt\n"), Catch::Contains("llm.backend"));
  CHECK_THROWS_WITH(read("llm:\n  openai:\n    max_retries: 99\n"), Catch::Contains("llm.openai.max_retries"));
  CHECK_THROWS_WITH(read("llm:\n  openai:\n    colour: red\n"), Catch::Contains("unknown key"));
  CHECK_THROWS_WITH(read("llm:\n  openai:\n    api_key: sk-1\n"), Catch::Contains("never read from config"));
  CHECK_THROWS_WITH(read("llm:\n  openai:\n    base_url: localhost:8080\n"), Catch::Contains("http://"));
  CHECK_THROWS_WITH(read("llm:\n  listen: 50051\n"), Catch::Contains("host:port"));
  CHECK(read("llm:\n  openai:\n    api: ollama\n").openai.api == "ollama");
}
