// libFuzzer entry: the config loader (common/config, the robot section, libs/servo_protocols' rig
// reader), fed any YAML text. The contract (common/README.md, CONVENTIONS): bad config is a
// ConfigError naming its key, never another exception, a crash or a value outside its range. Every
// key of the input is also read as each scalar type and as a list, as the services' readers do.
#include <cmath>
#include <string>
#include <vector>

#include "fuzz_support.h"
#include "nadine/common/config.h"
#include "nadine/common/robot_config.h"
#include "nadine/servo_protocols/rig_config.h"

using nadine::ConfigError;
using nadine::ConfigNode;
using nadine::fuzz::violated;

namespace {

// Bounded (the first keys of each node, the first items of each list, three levels), so each run
// stays fast while every reader path is reached.
void read_every_way(ConfigNode node, int depth) {
  if (depth > 3) return;
  std::vector<std::string> keys = node.keys();
  if (keys.size() > 6) keys.resize(6);
  for (const std::string& key : keys) {
    try { bool v = false; node.get(key, v); } catch (const ConfigError&) {}
    try { int v = 0; node.get(key, v, -100, 100); if (v < -100 || v > 100) violated("config: int outside its range"); } catch (const ConfigError&) {}
    try { std::uint16_t v = 0; node.get(key, v); } catch (const ConfigError&) {}
    try { std::int64_t v = 0; node.get(key, v); } catch (const ConfigError&) {}
    try {
      double v = 0;
      node.get(key, v, 0.0, 1.0);
      if (!(v >= 0.0 && v <= 1.0)) violated("config: double outside its range");
    } catch (const ConfigError&) {}
    try { std::string v; node.get(key, v); } catch (const ConfigError&) {}
    try { std::string v = "a"; node.get_choice(key, v, {"a", "b"}); if (v != "a" && v != "b") violated("config: choice"); } catch (const ConfigError&) {}
    try { std::vector<std::string> v; node.get(key, v); } catch (const ConfigError&) {}
    try { std::vector<double> v; node.get(key, v); } catch (const ConfigError&) {}
    try {
      auto items = node.items(key);
      if (items.size() > 3) items.resize(3);
      for (ConfigNode item : items) read_every_way(item, depth + 1);
    } catch (const ConfigError&) {}
    try { read_every_way(node.child(key), depth + 1); } catch (const ConfigError&) {}
  }
  try { node.finish(); } catch (const ConfigError&) {}
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    ConfigNode root = ConfigNode::parse(text, "fuzz.yaml");
    try {
      const nadine::RobotConfig robot = nadine::read_robot_config(root.child("robot"));
      if (robot.domain < 0 || robot.domain > 232) violated("config: robot.domain outside [0, 232]");
    } catch (const ConfigError&) {}
    read_every_way(root, 0);
  } catch (const ConfigError&) {
  }
  try {
    const nadine::servo::RigConfig rig = nadine::servo::read_rig_config(ConfigNode::parse(text, "rig.yaml"));
    for (const auto& joint : rig.joints) {
      if (joint.controller < 0 || joint.controller >= static_cast<int>(rig.controllers.size())) {
        violated("rig: a joint names no controller");
      }
      if (!std::isfinite(joint.min) || !std::isfinite(joint.max) || !std::isfinite(joint.neutral)) {
        violated("rig: a joint's device range is not finite");
      }
    }
  } catch (const ConfigError&) {
  }
  return 0;
}
