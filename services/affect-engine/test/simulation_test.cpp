// The simulator: script reading, the JSON-lines format, the nadine-affect binary.
#include "nadine/affect/simulation.h"

#include <array>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "affect_test_util.h"

using namespace nadine::affect;
using nadine::ConfigError;
using nadine::ConfigNode;

namespace {

// Example 2 as a script: the nervous host, anger 0.8 from u1 at t = 0, two ticks.
const char* kExample2 = R"(
personality: {O: 0.3, C: 0.5, E: 0.2, A: 0.4, N: 0.6}
settings: {}
tick_ms: 500
until_ms: 1000
events:
  - {t_ms: 0, emotion: anger, intensity: 0.8, cause: u1}
)";

SimulationScript script_of(const std::string& yaml) {
  return read_simulation_script(ConfigNode::parse(yaml));
}

std::string script_error(const std::string& yaml) {
  try {
    script_of(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::vector<std::string> lines_of(const std::vector<SimulationRecord>& records) {
  std::vector<std::string> out;
  for (const auto& r : records) out.push_back(to_json_line(r));
  return out;
}

std::string run_command(const std::string& command, int& status) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::array<char, 4096> buffer;
  std::size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) out.append(buffer.data(), n);
  status = pclose(pipe);
  return out;
}

Pad pad_of(const nlohmann::json& array) {
  REQUIRE(array.is_array());
  REQUIRE(array.size() == 3);
  return {array[0].get<double>(), array[1].get<double>(), array[2].get<double>()};
}

}  // namespace

TEST_CASE("The simulator reproduces Example 2 and writes the issue's JSON-lines format") {
  const SimulationScript script = script_of(kExample2);
  const std::vector<std::string> lines = lines_of(run_simulation(script));
  REQUIRE(lines.size() == 3);  // the event, then ticks at 500 and 1000

  const nlohmann::json event = nlohmann::json::parse(lines[0]);
  // Exactly these keys, in this order.
  std::vector<std::string> keys;
  const nlohmann::ordered_json ordered = nlohmann::ordered_json::parse(lines[0]);
  for (auto it = ordered.begin(); it != ordered.end(); ++it) keys.push_back(it.key());
  CHECK(keys == std::vector<std::string>{"t_ms", "kind", "emotion", "mood", "default_mood"});
  CHECK(event["t_ms"].is_number_integer());
  CHECK(event["t_ms"] == 0);
  CHECK(event["kind"] == "event");
  CHECK(event["emotion"]["label"] == "anger");
  CHECK(event["emotion"]["intensity"].get<double>() == Approx(0.867582).margin(1e-6));
  nadine::affect::test::check_pad(pad_of(event["emotion"]["pad"]), {-0.51, 0.59, 0.25}, 1e-12);
  nadine::affect::test::check_pad(pad_of(event["mood"]["pad"]), {0.164, 0.507, 0.152});
  CHECK(event["mood"]["octant"] == "Exuberant");
  CHECK(event["mood"]["strength"] == "moderate");
  CHECK(event["mood"].size() == 3);
  CHECK(event["emotion"].size() == 3);
  nadine::affect::test::check_pad(pad_of(event["default_mood"]), {0.164, 0.507, 0.152});

  const nlohmann::json tick = nlohmann::json::parse(lines[1]);
  CHECK(tick["t_ms"] == 500);
  CHECK(tick["kind"] == "tick");
  nadine::affect::test::check_pad(pad_of(tick["mood"]["pad"]), {0.153901, 0.508244, 0.153468});
  CHECK(tick["emotion"]["intensity"].get<double>() == Approx(0.842582).margin(1e-6));
  CHECK(nlohmann::json::parse(lines[2])["t_ms"] == 1000);
}

TEST_CASE("Numbers are printed in full double precision") {
  const std::vector<SimulationRecord> records = run_simulation(script_of(kExample2));
  const nlohmann::json tick = nlohmann::json::parse(to_json_line(records[1]));
  for (int i = 0; i < 3; ++i) CHECK(tick["mood"]["pad"][i].get<double>() == records[1].snapshot.mood[i]);
  CHECK(tick["emotion"]["intensity"].get<double>() == records[1].snapshot.emotion_intensity);
}

TEST_CASE("With no active emotion the line says neutral, 0 and [0,0,0]") {
  const auto records = run_simulation(script_of("personality: {O: 0.1}\nuntil_ms: 500\n"));
  REQUIRE(records.size() == 1);
  const nlohmann::json line = nlohmann::json::parse(to_json_line(records[0]));
  CHECK(line["emotion"]["label"] == "neutral");
  CHECK(line["emotion"]["intensity"] == 0.0);
  CHECK(pad_of(line["emotion"]["pad"]) == Pad{0, 0, 0});
}

TEST_CASE("Lines come in time order, a tick before an event at the same time, equal stamps in script order") {
  const SimulationScript script = script_of(R"(
personality: {O: 0, C: 0, E: 0, A: 0, N: 0}
settings: {modulation: none}
until_ms: 2000
events:
  - {t_ms: 1000, emotion: fear, intensity: 0.5}
  - {t_ms: 500, emotion: sadness, intensity: 0.4}
  - {t_ms: 1000, emotion: happiness, intensity: 0.9}
)");
  const std::vector<SimulationRecord> records = run_simulation(script);
  std::vector<std::pair<std::int64_t, SimulationRecord::Kind>> order;
  for (const auto& r : records) order.push_back({r.snapshot.t_ms, r.kind});
  using K = SimulationRecord::Kind;
  const std::vector<std::pair<std::int64_t, K>> expected = {
      {500, K::kTick},   {500, K::kEvent}, {1000, K::kTick}, {1000, K::kEvent},
      {1000, K::kEvent}, {1500, K::kTick}, {2000, K::kTick}};
  CHECK(order == expected);
  CHECK(script.events[1].label == EmotionLabel::kFear);
  CHECK(script.events[2].label == EmotionLabel::kHappiness);
  CHECK(records[4].snapshot.emotion == EmotionLabel::kHappiness);
}

TEST_CASE("Settings in a script reach the model") {
  const SimulationScript script = script_of(R"(
personality: {O: 0.3, C: 0.5, E: 0.2, A: 0.4, N: 0.6}
settings: {pull_mode: alma_literal}
until_ms: 500
events: [{t_ms: 0, emotion: anger, intensity: 0.8, cause: u1}]
)");
  const auto records = run_simulation(script);
  nadine::affect::test::check_pad(records.back().snapshot.mood, {0.155324, 0.503495, 0.151736});
}

TEST_CASE("Script errors name the key") {
  const std::pair<std::string, const char*> cases[] = {
      {"until_ms: 100\n", "personality"},
      {"personality: {O: 0}\n", "until_ms"},
      {"personality: {O: 2}\nuntil_ms: 10\n", "personality.O"},
      {"personality: {O: 0}\nuntil_ms: 10\nsettings: {decay_fn: cubic}\n", "settings.decay_fn"},
      {"personality: {O: 0}\nuntil_ms: 10\nsettings: {nonsense: 1}\n", "settings.nonsense"},
      {"personality: {O: 0}\nuntil_ms: 10\ntick_ms: 300\n", "emotion_decay_ms"},
      {"personality: {O: 0}\nuntil_ms: 10\ntick_ms: 250\nsettings: {tick_ms: 500}\n", "tick_ms"},
      {"personality: {O: 0}\nuntil_ms: 10\nevents: [{t_ms: 0, emotion: joy, intensity: 1}]\n",
       "events[0].emotion"},
      {"personality: {O: 0}\nuntil_ms: 10\nevents: [{t_ms: 20, emotion: fear, intensity: 1}]\n",
       "events[0].t_ms"},
      {"personality: {O: 0}\nuntil_ms: 10\nevents: [{emotion: fear, intensity: 1}]\n", "events[0].t_ms"},
      {"personality: {O: 0}\nuntil_ms: 10\nevents: [{t_ms: 0, emotion: fear, intensity: 1.5}]\n",
       "events[0].intensity"},
      {"personality: {O: 0}\nuntil_ms: 10\nevents: [{t_ms: 0, emotion: fear, intensity: 1, who: x}]\n",
       "events[0].who"},
      {"personality: {O: 0}\nuntil_ms: 10\nextra: 1\n", "extra"},
  };
  for (const auto& [yaml, key] : cases) {
    INFO(yaml);
    CHECK(script_error(yaml).find(key) != std::string::npos);
  }
}

TEST_CASE("The same script gives the same output") {
  std::ifstream file(NADINE_SOURCE_DIR "/services/affect-engine/examples/conversation.yaml");
  REQUIRE(file);
  std::stringstream text;
  text << file.rdbuf();
  const SimulationScript script = script_of(text.str());
  REQUIRE_FALSE(script.events.empty());
  CHECK(lines_of(run_simulation(script)) == lines_of(run_simulation(script)));
}

TEST_CASE("nadine-affect simulate prints the library's lines and writes a plot") {
  const std::string bin = NADINE_BINARY_DIR "/bin/nadine-affect";
  const std::string example = NADINE_SOURCE_DIR "/services/affect-engine/examples/conversation.yaml";
  const std::string png = NADINE_BINARY_DIR "/affect_test_plot.png";
  std::remove(png.c_str());
  int status = -1;
  const std::string out = run_command(bin + " simulate " + example + " --plot " + png, status);
  CHECK(status == 0);
  const auto script = load_simulation_script(example);
  REQUIRE(script);
  std::string expected;
  for (const auto& line : lines_of(run_simulation(*script))) expected += line + "\n";
  CHECK(out == expected);
  std::ifstream plot(png, std::ios::binary);
  REQUIRE(plot);
  char magic[8] = {};
  plot.read(magic, 8);
  CHECK(std::string(magic + 1, 3) == "PNG");

  run_command(bin + " simulate /nonexistent.yaml 2>/dev/null", status);
  CHECK(status != 0);
  run_command(bin + " bogus 2>/dev/null", status);
  CHECK(status != 0);
}
