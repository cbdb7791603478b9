// The demo scenario (configs/demo/scenario.yaml) in --text mode against the whole mesh: every
// step's expectation must hold (nadine-demo exits 0 only then).
#include <catch2/catch.hpp>

#include "demo_runner.h"

using namespace nadine::system_test;

TEST_CASE("the demo scenario holds on the whole offline mesh") {
  const DemoRun run = run_demo({"--scenario", scenario("scenario.yaml")});
  INFO(run.output);
  CHECK(run.output.find("PASS") != std::string::npos);
  REQUIRE(run.exit_code == 0);
}
