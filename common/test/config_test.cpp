#include <catch2/catch.hpp>

#include "nadine/common/config.h"

using nadine::ConfigError;
using nadine::ConfigNode;

namespace {
struct TickConfig {
  int tick_ms = 500;
  double gain = 1.0;
  std::string mode = "linear";
  bool enabled = false;
};

TickConfig read_tick(ConfigNode node) {
  TickConfig c;
  node.get("tick_ms", c.tick_ms, 1, 10000);
  node.get("gain", c.gain, 0.0, 2.0);
  node.get_choice("mode", c.mode, {"linear", "exponential"});
  node.get("enabled", c.enabled);
  node.finish();
  return c;
}

std::string error_of(const std::string& yaml, const char* section = "affect") {
  try {
    auto root = ConfigNode::parse(yaml, "robot.yaml");
    read_tick(root.child(section));
    root.finish();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("absent keys keep their defaults") {
  auto root = ConfigNode::parse("affect: {}\n");
  const TickConfig c = read_tick(root.child("affect"));
  CHECK(c.tick_ms == 500);
  CHECK(c.mode == "linear");
}

TEST_CASE("present keys are read") {
  auto root = ConfigNode::parse("affect:\n  tick_ms: 250\n  gain: 0.5\n  mode: exponential\n  enabled: true\n");
  const TickConfig c = read_tick(root.child("affect"));
  CHECK(c.tick_ms == 250);
  CHECK(c.gain == 0.5);
  CHECK(c.mode == "exponential");
  CHECK(c.enabled);
}

TEST_CASE("an unknown key is rejected with file, line and key path") {
  const std::string e = error_of("affect:\n  tick_ms: 250\n  tikc_ms: 3\n");
  CHECK(e == "robot.yaml:3: affect.tikc_ms: unknown key");
}

TEST_CASE("an out-of-range value names the key and the line") {
  const std::string e = error_of("# comment\naffect:\n  tick_ms: 0\n");
  CHECK(e.find("robot.yaml:3: affect.tick_ms:") == 0);
  CHECK(e.find("out of range") != std::string::npos);
}

TEST_CASE("a value of the wrong type is rejected") {
  CHECK(error_of("affect:\n  tick_ms: fast\n").find("affect.tick_ms") != std::string::npos);
  CHECK(error_of("affect:\n  tick_ms: 1.5\n").find("affect.tick_ms") != std::string::npos);
}

TEST_CASE("a choice outside the allowed set lists the choices") {
  const std::string e = error_of("affect:\n  mode: cubic\n");
  CHECK(e.find("affect.mode: 'cubic' is not one of: linear, exponential") != std::string::npos);
}

TEST_CASE("an unknown top-level section is rejected") {
  const std::string e = error_of("affect: {}\nafect: {}\n");
  CHECK(e == "robot.yaml:2: afect: unknown key");
}

TEST_CASE("a YAML syntax error names the line") {
  CHECK_THROWS_WITH(ConfigNode::parse("a: [1, 2\nb: 3\n", "bad.yaml"), Catch::Contains("bad.yaml:"));
}

TEST_CASE("environment overrides replace and add nested keys") {
  YAML::Node root = YAML::Load("affect:\n  tick_ms: 500\n");
  const char* env[] = {"NADINE__affect__tick_ms=250", "NADINE__memory__k=7", "OTHER=1", nullptr};
  nadine::apply_env_overrides(root, env);
  CHECK(root["affect"]["tick_ms"].as<int>() == 250);
  CHECK(root["memory"]["k"].as<int>() == 7);
}

TEST_CASE("list items carry their index in error paths") {
  auto root = ConfigNode::parse("joints:\n  - {name: jaw, max: 2}\n  - {name: eye, mx: 3}\n", "rig.yaml");
  auto items = root.items("joints");
  REQUIRE(items.size() == 2);
  std::string name;
  double max = 0;
  items[0].get("name", name);
  items[0].get("max", max);
  items[0].finish();
  items[1].get("name", name);
  items[1].get("max", max);
  CHECK_THROWS_WITH(items[1].finish(), "rig.yaml:3: joints[1].mx: unknown key");
}

TEST_CASE("a missing file is a clear error") {
  CHECK_THROWS_WITH(ConfigNode::load_file("/nonexistent/robot.yaml"), Catch::Contains("/nonexistent/robot.yaml"));
}

TEST_CASE("unsigned keys take their whole range and refuse negatives") {
  auto root = nadine::ConfigNode::parse("a: 18446744073709551615\nb: -1\n", "u.yaml");
  std::size_t a = 0, b = 0;
  root.get("a", a);
  CHECK(a == std::numeric_limits<std::size_t>::max());
  CHECK_THROWS_WITH(root.get("b", b), Catch::Contains("u.yaml:2: b:"));
}
