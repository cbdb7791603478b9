// Chaos: before each step of the demo conversation nadine-demo SIGKILLs the next service in turn;
// the supervisor restarts it, the step runs once its heartbeat is active again, every expectation
// must still hold, and at the end every user turn must be in the memory store.
#include <catch2/catch.hpp>

#include "demo_runner.h"

using namespace nadine::system_test;

TEST_CASE("every service killed in turn mid-conversation comes back and no turn is lost") {
  const DemoRun run = run_demo({"--chaos", "--scenario", scenario("chaos.yaml")});
  INFO(run.output);
  // Every launched service was killed at least once and came back.
  for (const char* service : {"llm-gateway", "tool-hub", "memory-store", "affect-engine", "agent", "animation-engine",
                              "actuator-sim", "actuator-bridge"}) {
    CHECK(run.output.find(std::string("SIGKILL ") + service) != std::string::npos);
  }
  CHECK(run.output.find("NOT back") == std::string::npos);
  CHECK(run.output.find("lacks the turn") == std::string::npos);
  REQUIRE(run.exit_code == 0);
}
