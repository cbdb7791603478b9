#include <catch2/catch.hpp>

#include "nadine/actuator/bridge_config.h"

using namespace nadine::actuator;
using nadine::ConfigNode;

TEST_CASE("The service's config.yaml section reads without errors") {
  ConfigNode root = ConfigNode::load_file(std::string(NADINE_SOURCE_DIR) + "/services/actuator-bridge/config.yaml", false);
  const BridgeConfig c = read_bridge_config(root.child("actuators"));
  CHECK(c.rig_file == "configs/robots/nadine_joints.yaml");
  CHECK(c.deactivate_timeout_ms == 2000);
  root.finish();
}

TEST_CASE("Bridge config has the documented defaults and checks its ranges") {
  const BridgeConfig defaults = read_bridge_config(ConfigNode::parse("{}").child("actuators"));
  CHECK(defaults.tick_hz == 50);
  CHECK(defaults.safe_after_ms == 200);
  CHECK(defaults.hold_after_ms == 60);
  CHECK(defaults.estop_mode == "hold");
  CHECK(defaults.realtime_priority == 0);  // real-time scheduling is off unless asked for
  CHECK(read_bridge_config(ConfigNode::parse("actuators: {realtime_priority: 80}").child("actuators")).realtime_priority ==
        80);
  CHECK_THROWS_WITH(read_bridge_config(ConfigNode::parse("actuators: {realtime_priority: 120}").child("actuators")),
                    Catch::Contains("realtime_priority"));
  CHECK_THROWS_WITH(read_bridge_config(ConfigNode::parse("actuators: {estop_mode: brake}").child("actuators")),
                    Catch::Contains("estop_mode"));
  CHECK_THROWS_WITH(read_bridge_config(ConfigNode::parse("actuators: {hold_after_ms: 300, safe_after_ms: 200}")
                                           .child("actuators")),
                    Catch::Contains("safe_after_ms"));
}
