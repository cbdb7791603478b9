// The topic table's publishers and subscribers (topic_access) against what the code really
// creates: every Publisher<T>::create / Subscriber<T>::create / subscribe<T>(..., topics::kX) in the
// adapters, the CLI and the demo. A grant the code needs but the table lacks would make the
// secured robot refuse its own service; a grant the table gives but no code uses is excess
// privilege. Both fail here.
#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "nadine/dds/topics.h"

namespace fs = std::filesystem;
namespace t = nadine::dds::topics;
using nadine::dds::TopicSpec;

namespace {

const std::map<std::string, const TopicSpec*>& constants() {
  static const std::map<std::string, const TopicSpec*> m = {
      {"kVideoFrame", &t::kVideoFrame},
      {"kAudioChunk", &t::kAudioChunk},
      {"kFaces", &t::kFaces},
      {"kUserState", &t::kUserState},
      {"kVoiceActivity", &t::kVoiceActivity},
      {"kUtterance", &t::kUtterance},
      {"kRobotResponse", &t::kRobotResponse},
      {"kDialogueTurn", &t::kDialogueTurn},
      {"kAgentStatus", &t::kAgentStatus},
      {"kMemoryEvent", &t::kMemoryEvent},
      {"kAffectState", &t::kAffectState},
      {"kRobotSpeech", &t::kRobotSpeech},
      {"kAudioOut", &t::kAudioOut},
      {"kAnimationFrame", &t::kAnimationFrame},
      {"kActuatorState", &t::kActuatorState},
      {"kEmergencyStop", &t::kEmergencyStop},
      {"kHeartbeat", &t::kHeartbeat},
      {"kSimActuatorState", &t::kSimActuatorState},
  };
  return m;
}

// "publish sensor/video_frame" / "subscribe ..." per identity.
using Uses = std::map<std::string, std::set<std::string>>;

std::string read(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void scan(const std::string& s, const std::string& identity, Uses& uses) {
  // Publisher<T>::create(participant, dds::topics::kX) and the dashboard's subscribe<T>(participant, t::kX).
  static const std::regex call(R"((Publisher|Subscriber)<[\w:]+>::create\(\s*[^,;]+,\s*(?:[\w:]*::)?(k\w+))"
                               R"(|\bsubscribe<[\w:]+>\(\s*[^,;]+,\s*(?:[\w:]*::)?(k\w+))");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), call); it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    const bool publishes = m[1].matched && m[1] == "Publisher";
    const std::string constant = m[2].matched ? m[2].str() : m[3].str();
    const auto found = constants().find(constant);
    if (found == constants().end()) continue;  // bench topics, the simulator's alias (checked below)
    uses[identity].insert(std::string(publishes ? "publish " : "subscribe ") +
                          std::string(found->second->name));
  }
}

Uses uses_in_code() {
  const fs::path root = NADINE_SOURCE_DIR;
  Uses uses;
  auto scan_dir = [&](const fs::path& dir, const std::string& identity, const std::string& only_file = "") {
    for (const auto& entry : fs::recursive_directory_iterator(dir)) {
      const std::string path = entry.path().string();
      if (!entry.is_regular_file() || entry.path().extension() != ".cpp") continue;
      if (path.find("/test/") != std::string::npos || path.find("/bench/") != std::string::npos) continue;
      if (!only_file.empty() && entry.path().filename() != only_file) continue;
      if (only_file.empty() && entry.path().filename() == "bench_e2e.cpp") continue;
      if (only_file.empty() && entry.path().filename() == "bench_turn_taking.cpp") continue;
      scan(read(entry.path()), identity, uses);
    }
  };
  for (const auto& service : fs::directory_iterator(root / "services")) {
    if (service.is_directory()) scan_dir(service.path(), service.path().filename().string());
  }
  scan_dir(root / "tools/demo", "nadine-demo");
  scan_dir(root / "tools/demo", "nadine-bench-e2e", "bench_e2e.cpp");
  scan_dir(root / "tools/demo", "nadine-bench-turn-taking", "bench_turn_taking.cpp");
  // The CLI's commands name their participants "nadine-status", "nadine-chat", "nadine-say".
  {
    const std::string s = read(root / "tools/cli/src/commands.cpp");
    static const std::regex command(R"re(participant_for\([\w.]+,\s*"([\w-]+)"\))re");
    std::vector<std::pair<std::size_t, std::string>> starts;
    for (auto it = std::sregex_iterator(s.begin(), s.end(), command); it != std::sregex_iterator(); ++it)
      starts.emplace_back(static_cast<std::size_t>(it->position()), (*it)[1].str());
    for (std::size_t i = 0; i < starts.size(); ++i) {
      const std::size_t end = i + 1 < starts.size() ? starts[i + 1].first : s.size();
      scan(s.substr(starts[i].first, end - starts[i].first), starts[i].second, uses);
    }
  }
  // chat and say reach the agent through AgentLink (tools/cli/src/agent_link_adapter.cpp, raw Fast
  // DDS endpoints so that the agent's GUID is visible): utterances out, responses and heartbeats in,
  // and for chat (with_presence=true) perception/user_state out.
  {
    const std::string link = read(root / "tools/cli/src/agent_link_adapter.cpp");
    const std::string commands = read(root / "tools/cli/src/commands.cpp");
    REQUIRE(link.find("topics::kUtterance") != std::string::npos);
    REQUIRE(link.find("topics::kRobotResponse") != std::string::npos);
    REQUIRE(link.find("topics::kHeartbeat") != std::string::npos);
    REQUIRE(link.find("topics::kUserState") != std::string::npos);
    for (const std::string identity : {"nadine-chat", "nadine-say"}) {
      uses[identity].insert("publish perception/utterance");
      uses[identity].insert("subscribe dialogue/robot_response");
      uses[identity].insert("subscribe system/heartbeat");
    }
    REQUIRE(commands.find("/*with_presence=*/true") != std::string::npos);
    uses["nadine-chat"].insert("publish perception/user_state");
  }
  // The simulator publishes through its alias kSimActuatorState (sim_topic.h) with its own participant.
  uses["actuator-sim"].insert("publish sim/actuator_state");
  // run_service gives every service a heartbeat publisher (common/dds/src/service_node.cpp).
  REQUIRE(read(root / "common/dds/src/service_node.cpp")
              .find("Publisher<nadine::Heartbeat>::create(participant_, topics::kHeartbeat)") !=
          std::string::npos);
  for (const auto& service : fs::directory_iterator(root / "services")) {
    const std::string mains = read(service.path() / "main.cpp") + read(service.path() / "src/main.cpp");
    if (mains.find("run_service(") != std::string::npos)
      uses[service.path().filename().string()].insert("publish system/heartbeat");
  }
  return uses;
}

Uses uses_in_table() {
  Uses uses;
  for (std::string_view identity : nadine::dds::access_identities()) {
    if (identity == nadine::dds::kReadsEverything) continue;
    const auto grants = nadine::dds::grants_of(identity);
    for (auto topic : grants.publish) uses[std::string(identity)].insert("publish " + std::string(topic));
    for (auto topic : grants.subscribe) uses[std::string(identity)].insert("subscribe " + std::string(topic));
  }
  return uses;
}

}  // namespace

TEST_CASE("the topic table grants exactly what the adapters, the CLI and the demo create") {
  const Uses code = uses_in_code();
  const Uses table = uses_in_table();
  REQUIRE(code.count("animation-engine") == 1);  // the scan found the adapters at all
  for (const auto& [identity, needed] : code) {
    const auto granted = table.count(identity) ? table.at(identity) : std::set<std::string>{};
    for (const std::string& use : needed) {
      INFO(identity << " creates '" << use << "' but topic_access() does not grant it");
      CHECK(granted.count(use) == 1);
    }
  }
  for (const auto& [identity, granted] : table) {
    if (identity == "operator") continue;  // the emergency-stop button is outside this repository's code
    const auto needed = code.count(identity) ? code.at(identity) : std::set<std::string>{};
    for (const std::string& use : granted) {
      INFO("topic_access() grants " << identity << " '" << use << "' but no code of it does that");
      CHECK(needed.count(use) == 1);
    }
  }
}

TEST_CASE("the table has one access row per topic, and the rules of the robot hold") {
  const auto& rows = nadine::dds::topic_access();
  REQUIRE(rows.size() == nadine::dds::all_topics().size());
  for (std::size_t i = 0; i < rows.size(); ++i) CHECK(rows[i].topic == nadine::dds::all_topics()[i]);
  auto row = [&](const TopicSpec& spec) {
    return *std::find_if(rows.begin(), rows.end(), [&](const auto& r) { return r.topic == &spec; });
  };
  using V = std::vector<std::string_view>;
  // Only the sensors (and the demo, which is the world at the sensor boundary) publish sensor/*.
  CHECK(row(t::kVideoFrame).publishers == V{"sensor-gateway", "nadine-demo"});
  CHECK(row(t::kAudioChunk).publishers == V{"sensor-gateway", "nadine-demo"});
  // Only animation-engine moves the robot; only the bridge and the dashboard read the frames.
  CHECK(row(t::kAnimationFrame).publishers == V{"animation-engine"});
  CHECK(row(t::kAnimationFrame).subscribers == V{"actuator-bridge", "dashboard"});
  // The spy reads everything and writes nothing.
  const auto spy = nadine::dds::grants_of(nadine::dds::kReadsEverything);
  CHECK(spy.publish.empty());
  CHECK(spy.subscribe.size() == nadine::dds::all_topics().size());
  CHECK(nadine::dds::grants_of("nobody").subscribe.empty());
}
