// Issue 2, "done when": `nadine up` starts the services and `nadine status` lists them. The whole
// default launch list but the actuator simulator (its pseudo-terminals live at fixed /tmp paths
// that a concurrent test may hold; actuator-bridge runs without it and says so) is started on this
// test's private domain, and `nadine status`, a late-joining participant, must list each of the
// eleven services alive, three times in a row. On Fast DDS's default of 10 instances (the
// heartbeat topic is keyed by service) it fails: even this test's own reader never sees the 11th.
// With a 3 s announcement period nadine status missed services in 2 runs of 10 by hand; this test
// was not run that way.
#include <catch2/catch.hpp>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "nadine/common/lifecycle.h"
#include "nadine/dds/endpoint.h"
#include "nadine/dds/test_participants.h"
#include "nadine/dds/topics.h"
#include "nadine_child.h"

namespace fs = std::filesystem;
namespace ndds = nadine::dds;
using nadine::system_test::bin_dir;
using nadine::system_test::Child;
using namespace std::chrono_literals;

namespace {

const std::vector<std::string> kServices = {"llm-gateway",      "tool-hub",        "memory-store",   "affect-engine",
                                            "agent",            "animation-engine", "actuator-bridge", "sensor-gateway",
                                            "vision",           "asr-bridge",      "dashboard"};

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ",") + n;
  return out;
}

}  // namespace

TEST_CASE("nadine status lists every service nadine up started", "[system]") {
  const fs::path dir = fs::temp_directory_path() / ("nadine-up-status-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "data");
  const fs::path config = dir / "robot.yaml";
  {
    // The default robot, with its own data directory and launch list.
    std::ofstream out(config);
    out << "robot:\n  name: Nadine\n  data_dir: " << (dir / "data").string() << "\n  log_level: info\n"
        << "services:\n  grace_ms: 3000\n  launch:\n";
    for (const auto& s : kServices) out << "    - " << s << "\n";
  }
  const std::string domain = std::to_string(ndds::testing::test_domain());

  // Wait for every heartbeat to say active before asking (a subscriber of our own, which also
  // needs more than ten instances).
  std::mutex mutex;
  std::condition_variable changed;
  std::map<std::string, std::uint8_t> state;
  auto participant = ndds::testing::participant("a");
  auto beats = ndds::Subscriber<nadine::Heartbeat>::create(participant, ndds::topics::kHeartbeat,
                                                           [&](const nadine::Heartbeat& h) {
                                                             std::lock_guard lock(mutex);
                                                             state[h.service().to_string()] = h.state();
                                                             changed.notify_all();
                                                           })
                   .value();
  Child up({bin_dir() + "/nadine", "up", "--config", config.string(), "--domain", domain, "--only", joined(kServices)},
           dir / "up.log");
  {
    std::unique_lock lock(mutex);
    const bool all_active = changed.wait_for(lock, 90s, [&] {
      for (const auto& s : kServices) {
        auto it = state.find(s);
        if (it == state.end() || it->second != static_cast<std::uint8_t>(nadine::LifecycleState::kActive)) return false;
      }
      return true;
    });
    INFO(up.output());
    REQUIRE(all_active);
  }

  for (int run = 1; run <= 3; ++run) {
    const fs::path log = dir / ("status_" + std::to_string(run) + ".txt");
    Child status({bin_dir() + "/nadine", "status", "--config", config.string(), "--domain", domain}, log);
    const int rc = status.wait();
    const std::string out = status.output();
    INFO("nadine status, run " << run << ":\n" << out);
    CHECK(rc == 0);
    for (const auto& s : kServices) CHECK(out.find("\n" + s + " ") != std::string::npos);
    CHECK(out.find(std::to_string(kServices.size()) + " of " + std::to_string(kServices.size()) + " alive") !=
          std::string::npos);
  }
  CHECK(up.stop() == 0);
  fs::remove_all(dir);
}
