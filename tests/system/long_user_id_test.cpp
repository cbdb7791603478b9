// Issue #19: user ids of 64 bytes. A scenario (long_user_id.yaml) whose visitor's id is a 64-byte
// URN is played by nadine-demo against the whole mesh: the robot greets and answers her, and her
// memory, read back by that id, holds what she said. With the old string<11> bound the id was cut
// to "urn:uuid:0f" on the wire, and the scenario reader refused it outright.
#include <catch2/catch.hpp>

#include "demo_runner.h"

using namespace nadine::system_test;

TEST_CASE("a 64-byte user id goes through utterance, answer and memory whole", "[system]") {
  const DemoRun run = run_demo({"--scenario", std::string(NADINE_SOURCE_DIR) + "/tests/system/long_user_id.yaml"});
  INFO(run.output);
  CHECK(run.exit_code == 0);
  // The scenario really ran: the visitor was answered and her memory was checked.
  CHECK(run.output.find("memory of Mei holds") != std::string::npos);
}
