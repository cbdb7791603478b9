#pragma once
// The bridge's own settings (section `actuators` of the robot config), and the names the bridge
// uses from libs/servo_protocols (the rig, the byte types) in its own namespace.
#include <string>

#include "nadine/common/config.h"
#include "nadine/servo_protocols/crc.h"
#include "nadine/servo_protocols/rig_config.h"

namespace nadine::actuator {

using servo::Bytes;
using servo::ByteView;
using servo::ControllerConfig;
using servo::JointConfig;
using servo::kDeviceLimitHeadroom;
using servo::load_rig_file;
using servo::Protocol;
using servo::read_rig_config;
using servo::RigConfig;
using servo::to_string;

// The bridge's own settings (section `actuators` of the robot config).
struct BridgeConfig {
  std::string rig_file = "configs/robots/nadine_joints.yaml";  // relative to the source tree
  double tick_hz = 50.0;                                       // control loop rate
  double state_hz = 25.0;                                      // control/actuator_state publish rate
  int hold_after_ms = 60;                    // no valid frame for this long: hold the last limited target
  int safe_after_ms = 200;                   // no valid frame for this long: ease to the safe pose, fault
  double safe_velocity = 0.5;                // normalised/s cap while easing to the safe pose or neutral
  std::string estop_mode = "hold";           // hold (stop, stay powered) | relax (pulses / torque off)
  std::string estop_resume = "fresh_frame";  // after release: fresh_frame | explicit (enable call)
  int reconnect_min_ms = 100;                // first retry after a port is lost
  int reconnect_max_ms = 2000;               // back-off ceiling
  int write_timeout_ms = 5;                  // a write that cannot finish in this time is a bus fault
  int deactivate_timeout_ms = 2000;          // longest ramp to the safe pose before the power goes off
  int realtime_priority = 0;                 // > 0: the servo loop runs under SCHED_FIFO at this priority
};

BridgeConfig read_bridge_config(ConfigNode node);

}  // namespace nadine::actuator
