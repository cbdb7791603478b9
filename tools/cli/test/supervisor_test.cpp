#include <catch2/catch.hpp>

#include <signal.h>

#include <sstream>

#include "nadine/cli/supervisor.h"

using nadine::cli::ChildSpec;
using nadine::cli::Supervisor;
using namespace std::chrono_literals;

namespace {
Supervisor::Clock::time_point deadline(std::chrono::seconds s) { return Supervisor::Clock::now() + s; }
}  // namespace

TEST_CASE("the supervisor restarts a killed child and prefixes its output") {
  std::ostringstream out;
  Supervisor sup({{"sleeper", {"/bin/sh", "-c", "echo hello from $$; exec sleep 60"}, true}}, {50ms, 200ms, 10s, 2s, false},
                 out);
  sup.start_all();
  const pid_t first = sup.pid_of("sleeper");
  REQUIRE(first > 0);
  const auto end = deadline(std::chrono::seconds(10));
  while (out.str().find("hello from " + std::to_string(first)) == std::string::npos && Supervisor::Clock::now() < end)
    sup.poll(20ms);
  kill(first, SIGKILL);
  while ((sup.restarts_of("sleeper") == 0 || sup.pid_of("sleeper") == 0) && Supervisor::Clock::now() < end) sup.poll(20ms);
  CHECK(sup.restarts_of("sleeper") == 1);
  CHECK(sup.pid_of("sleeper") != first);
  CHECK(sup.pid_of("sleeper") > 0);
  while (out.str().find("hello from " + std::to_string(sup.pid_of("sleeper"))) == std::string::npos &&
         Supervisor::Clock::now() < end)
    sup.poll(20ms);
  sup.stop_all();
  const std::string log = out.str();
  CHECK(log.find("sleeper | hello from " + std::to_string(first)) != std::string::npos);
  CHECK(log.find("killed by signal 9; restarting") != std::string::npos);
  CHECK(sup.pid_of("sleeper") == 0);
}

TEST_CASE("a child that exits cleanly or with a config error is not restarted") {
  std::ostringstream out;
  Supervisor sup({{"done", {"/bin/true"}, true}, {"badconfig", {"/bin/sh", "-c", "exit 2"}, true}}, {50ms, 200ms, 10s, 2s, false}, out);
  sup.start_all();
  const auto end = deadline(std::chrono::seconds(5));
  while ((sup.pid_of("done") != 0 || sup.pid_of("badconfig") != 0) && Supervisor::Clock::now() < end) sup.poll(20ms);
  for (int i = 0; i < 10; ++i) sup.poll(20ms);
  CHECK(sup.restarts_of("done") == 0);
  CHECK(sup.restarts_of("badconfig") == 0);
  CHECK(out.str().find("badconfig | exited with status 2; not restarted") != std::string::npos);
}

TEST_CASE("a child that ignores SIGTERM is killed after the grace period") {
  std::ostringstream out;
  Supervisor sup({{"stubborn", {"/bin/sh", "-c", "trap '' TERM; echo ready; while true; do sleep 1; done"}, true}},
                 {50ms, 200ms, 10s, 300ms, false}, out);
  sup.start_all();
  const auto end = deadline(std::chrono::seconds(5));
  while (out.str().find("ready") == std::string::npos && Supervisor::Clock::now() < end) sup.poll(20ms);
  sup.stop_all();
  CHECK(out.str().find("SIGKILL") != std::string::npos);
  CHECK(sup.pid_of("stubborn") == 0);
}
