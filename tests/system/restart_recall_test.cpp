// A user's second session recalls the first across a restart of every service: two nadine-demo
// runs on one data directory (session1.yaml, then session2.yaml); the second greets Anna by name,
// recalls what she said, finds her words in memory and does not take Ben for her.
#include <catch2/catch.hpp>

#include "demo_runner.h"

using namespace nadine::system_test;

TEST_CASE("the second session recalls the first across a restart of every service") {
  const std::string data = fresh_dir("restart");
  REQUIRE(!data.empty());
  const DemoRun first = run_demo({"--scenario", scenario("session1.yaml"), "--data-dir", data});
  INFO(first.output);
  REQUIRE(first.exit_code == 0);
  const DemoRun second = run_demo({"--scenario", scenario("session2.yaml"), "--data-dir", data});
  INFO(second.output);
  REQUIRE(second.exit_code == 0);
  std::filesystem::remove_all(data);
}
