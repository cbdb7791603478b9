// The demo scenario (configs/demo/scenario.yaml) through the robot's senses against the whole
// mesh: the visitors' faces (Debian sample images) go to vision as camera frames and their lines,
// spoken by flite, to asr-bridge as microphone audio. Every step must hold: enrolled once,
// recognised on return, a second person kept apart, heard, answered, remembered.
#include <catch2/catch.hpp>

#include "demo_runner.h"

using namespace nadine::system_test;

TEST_CASE("the demo scenario holds when the visitors are seen and heard") {
  const DemoRun run = run_demo({"--scenario", scenario("scenario.yaml")}, "", Visitors::kThroughTheSenses);
  INFO(run.output);
  CHECK(run.output.find("visitors come through the senses") != std::string::npos);
  CHECK(run.output.find("enrolled") != std::string::npos);
  CHECK(run.output.find("recognised") != std::string::npos);
  CHECK(run.output.find("PASS") != std::string::npos);
  REQUIRE(run.exit_code == 0);
}
