#include "nadine/actuator/bridge_config.h"

namespace nadine::actuator {

BridgeConfig read_bridge_config(ConfigNode node) {
  BridgeConfig c;
  node.get("rig_file", c.rig_file);
  node.get("tick_hz", c.tick_hz, 1, 1000);
  node.get("state_hz", c.state_hz, 0.1, 1000);
  node.get("hold_after_ms", c.hold_after_ms, 1, 10000);
  node.get("safe_after_ms", c.safe_after_ms, 1, 60000);
  node.get("safe_velocity", c.safe_velocity, 0.01, 100);
  node.get_choice("estop_mode", c.estop_mode, {"hold", "relax"});
  node.get_choice("estop_resume", c.estop_resume, {"fresh_frame", "explicit"});
  node.get("reconnect_min_ms", c.reconnect_min_ms, 1, 60000);
  node.get("reconnect_max_ms", c.reconnect_max_ms, 1, 600000);
  node.get("write_timeout_ms", c.write_timeout_ms, 0, 1000);
  node.get("deactivate_timeout_ms", c.deactivate_timeout_ms, 0, 600000);
  node.get("realtime_priority", c.realtime_priority, 0, 99);
  if (c.safe_after_ms < c.hold_after_ms) node.fail("safe_after_ms", "must not be below hold_after_ms");
  if (c.reconnect_max_ms < c.reconnect_min_ms)
    node.fail("reconnect_max_ms", "must not be below reconnect_min_ms");
  node.finish();
  return c;
}

}  // namespace nadine::actuator
