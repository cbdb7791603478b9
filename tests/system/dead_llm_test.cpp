// The LLM backend pointed at a dead port: llm-gateway falls back to the reflex brain, the demo's
// conversation still holds, and the gateway logs a warning saying so.
#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

#include "demo_runner.h"

using namespace nadine::system_test;

TEST_CASE("a dead LLM port is answered by reflex with a warning") {
  const std::string data = fresh_dir("dead-llm");
  REQUIRE(!data.empty());
  const DemoRun run = run_demo({"--scenario", scenario("session1.yaml"), "--data-dir", data}, "NADINE_LLM_URL=http://127.0.0.1:1");
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  std::ifstream log(data + "/services.log");
  std::stringstream text;
  text << log.rdbuf();
  INFO(text.str().substr(0, 4000));
  CHECK(text.str().find("answering from the reflex backend") != std::string::npos);
  std::filesystem::remove_all(data);
}
