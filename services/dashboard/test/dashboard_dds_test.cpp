// Over DDS: the adapter folds real mesh messages into the state; then the dashboard executable
// runs as a child process on the test domain and its SSE stream shows what the test publishes.
#include <catch2/catch.hpp>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <regex>

#include "dashboard_adapter.h"
#include "nadine/dds/test_participants.h"
#include "nadine/dds/topics.h"

using namespace std::chrono_literals;
using json = nlohmann::json;
namespace d = nadine::dashboard;
namespace ndds = nadine::dds;

namespace {

// Waits for events until `done(snapshot)` holds; false after 20 s of nothing matching.
template <class F>
bool wait_until(d::DashboardState& state, F done) {
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  std::uint64_t seen = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (done(json::parse(state.snapshot_json()))) return true;
    seen = state.last_seq();
    state.wait_for_events(seen, 1000ms);
  }
  return done(json::parse(state.snapshot_json()));
}

}  // namespace

TEST_CASE("the adapter turns mesh messages into dashboard state") {
  d::DashboardConfig config;
  config.face_event_ms = 0;
  d::DashboardState state(config, nadine::SystemClock::instance());
  auto adapter = d::DashboardAdapter::create(ndds::testing::participant("a"), state);
  REQUIRE(adapter);
  auto b = ndds::testing::participant("b");
  auto responses = ndds::Publisher<nadine::RobotResponse>::create(b, ndds::topics::kRobotResponse).value();
  auto utterances = ndds::Publisher<nadine::Utterance>::create(b, ndds::topics::kUtterance).value();
  auto affect = ndds::Publisher<nadine::AffectState>::create(b, ndds::topics::kAffectState).value();
  auto users = ndds::Publisher<nadine::UserState>::create(b, ndds::topics::kUserState).value();
  auto actuators = ndds::Publisher<nadine::ActuatorState>::create(b, ndds::topics::kActuatorState).value();
  auto agent = ndds::Publisher<nadine::AgentStatus>::create(b, ndds::topics::kAgentStatus).value();
  REQUIRE(responses->wait_for_matched(1, 20s));
  REQUIRE(utterances->wait_for_matched(1, 20s));
  REQUIRE(affect->wait_for_matched(1, 20s));
  REQUIRE(users->wait_for_matched(1, 20s));
  REQUIRE(actuators->wait_for_matched(1, 20s));
  REQUIRE(agent->wait_for_matched(1, 20s));

  nadine::UserState user;
  user.user_id("u-9");
  user.present(true);
  user.name("Alice");
  user.emotion("happiness");
  user.location().bearing_deg(15.0f);
  REQUIRE(users->write(user));
  REQUIRE(wait_until(state, [](const json& s) { return s["users"].size() == 1; }));

  nadine::Utterance u;
  u.utterance_id("utt-1");
  u.user_id("u-9");
  u.text("what is the weather");
  u.is_final(true);
  REQUIRE(utterances->write(u));

  nadine::RobotResponse r;
  r.response_id("resp-1");
  r.utterance_id("utt-1");
  r.user_id("u-9");
  r.text("I cannot reach the weather service.");
  r.is_last_segment(true);
  r.appraisal().emotion("sadness");
  r.appraisal().intensity(0.3f);
  nadine::ToolUse tool;
  tool.name("weather");
  tool.arguments_json(R"({"city":"here"})");
  tool.error("unreachable");
  r.tool_calls().push_back(tool);
  r.timings().total_ms(120.0f);
  r.retrieved_json(R"({"memories":[]})");
  REQUIRE(responses->write(r));

  nadine::AffectState a;
  a.mood().pad().p(0.25);
  a.mood().pad().a(-0.1);
  a.mood().octant("Relaxed");
  REQUIRE(affect->write(a));

  nadine::AgentStatus status;
  status.state("speaking");
  REQUIRE(agent->write(status));

  // Best effort, so repeat until one arrives.
  nadine::ActuatorState act;
  act.state("active");
  nadine::JointState jaw;
  jaw.name("jaw_open");
  jaw.measured(0.6f);
  act.joints().push_back(jaw);
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  bool face = false;
  while (!face && std::chrono::steady_clock::now() < deadline) {
    REQUIRE(actuators->write(act));
    state.wait_for_events(state.last_seq(), 100ms);
    face = json::parse(state.snapshot_json())["face"]["source"] == "actuator";
  }
  REQUIRE(face);

  REQUIRE(wait_until(state, [](const json& s) {
    return s["chat"].size() == 2 && s["mood"]["history"].size() >= 1 && s["agent"]["state"] == "speaking";
  }));
  const json s = json::parse(state.snapshot_json());
  CHECK(s["chat"][0]["name"] == "Alice");
  CHECK(s["chat"][0]["text"] == "what is the weather");
  CHECK(s["chat"][1]["text"] == "I cannot reach the weather service.");
  CHECK(s["chat"][1]["tool_calls"][0]["error"] == "unreachable");
  CHECK(s["chat"][1]["emotion"] == "sadness");
  CHECK(s["mood"]["current"]["p"].get<double>() == Approx(0.25));
  CHECK(s["face"]["channels"]["jaw_open"].get<double>() == Approx(0.6));
  CHECK(s["users"][0]["bearing_deg"].get<double>() == Approx(15.0));
  bool counted = false;
  for (const json& t : s["health"]["topics"]) {
    if (t["topic"] == "dialogue/robot_response") counted = t["total"] == 1;
  }
  CHECK(counted);
}

TEST_CASE("the dashboard executable serves what the mesh publishes") {
  const char* bin_dir = std::getenv("NADINE_BIN_DIR");
  const std::string bin = std::string(bin_dir ? bin_dir : NADINE_BINARY_DIR "/bin") + "/dashboard";
  const std::string config_path = NADINE_BINARY_DIR "/dashboard_dds_test_config.yaml";
  {
    std::ofstream config(config_path);
    config << "dashboard:\n  listen: 127.0.0.1:0\n  health_period_ms: 200\n";
  }
  auto affect = ndds::Publisher<nadine::AffectState>::create(ndds::testing::participant("b"),
                                                             ndds::topics::kAffectState);
  REQUIRE(affect);

  int out[2];
  REQUIRE(pipe(out) == 0);
  const std::string domain = std::to_string(ndds::testing::test_domain());
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    dup2(out[1], 1);
    dup2(out[1], 2);
    close(out[0]);
    execl(bin.c_str(), bin.c_str(), "--config", config_path.c_str(), "--domain", domain.c_str(), "--log-level",
          "info", static_cast<char*>(nullptr));
    _exit(127);
  }
  close(out[1]);

  // The service logs its URL once it listens (port 0: the OS chose it).
  FILE* log = fdopen(out[0], "r");
  REQUIRE(log != nullptr);
  int port = 0;
  char line[4096];
  const std::regex url("dashboard at http://127\\.0\\.0\\.1:([0-9]+)/");
  while (port == 0 && std::fgets(line, sizeof line, log) != nullptr) {
    std::cmatch m;
    if (std::regex_search(line, m, url)) port = std::stoi(m[1].str());
  }
  REQUIRE(port > 0);
  // Keep draining the child's log so it never blocks on a full pipe.
  std::thread drain([log] {
    char buffer[4096];
    while (std::fgets(buffer, sizeof buffer, log) != nullptr) {
    }
    std::fclose(log);
  });

  REQUIRE((*affect)->wait_for_matched(1, 20s));
  nadine::AffectState a;
  a.mood().pad().p(0.33);
  a.mood().octant("Exuberant");
  REQUIRE((*affect)->write(a));

  // Read the SSE stream until the mood arrived and the dashboard's own heartbeat shows up alive.
  bool mood_seen = false, self_alive = false;
  std::string buffer;
  httplib::Client client("127.0.0.1", port);
  client.set_read_timeout(20, 0);
  auto res = client.Get("/events", [&](const char* data, std::size_t size) {
    buffer.append(data, size);
    std::size_t end;
    while ((end = buffer.find("\n\n")) != std::string::npos) {
      const std::string block = buffer.substr(0, end);
      buffer.erase(0, end + 2);
      const std::size_t at = block.find("data: ");
      if (at == std::string::npos) continue;
      const json data = json::parse(block.substr(at + 6));
      const bool snapshot = block.find("event: snapshot") != std::string::npos;
      const json* mood = snapshot ? &data["mood"]["current"] : (data.contains("current") ? &data["current"] : nullptr);
      if (mood && mood->is_object() && std::abs((*mood)["p"].get<double>() - 0.33) < 1e-6) mood_seen = true;
      const json* health = snapshot ? &data["health"] : (data.contains("services") ? &data : nullptr);
      if (health) {
        for (const json& s : (*health)["services"]) {
          if (s["service"] == "dashboard" && s["alive"] == true && s["state"] == "active") self_alive = true;
        }
      }
    }
    return !(mood_seen && self_alive);
  });
  CHECK(mood_seen);
  CHECK(self_alive);

  auto page = client.Get("/");
  REQUIRE(page);
  CHECK(page->status == 200);
  CHECK(page->body.find("<svg id=\"face\"") != std::string::npos);

  REQUIRE(kill(child, SIGTERM) == 0);
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  drain.join();
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
}
