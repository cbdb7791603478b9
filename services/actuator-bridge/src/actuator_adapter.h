#pragma once
// DDS binding of the actuator bridge: control/animation_frame and control/estop in,
// control/actuator_state out. The only file of the service that includes DDS headers.
#include <memory>

#include "nadine/actuator/actuator_bridge.h"
#include "nadine/dds/endpoint.h"

namespace nadine::actuator {

// The bridge's state in the 16 characters of ActuatorState.state.
const char* state_label(const ActuatorState& state);

class ActuatorAdapter {
 public:
  static Result<std::unique_ptr<ActuatorAdapter>> create(std::shared_ptr<dds::Participant> participant,
                                                         ActuatorBridge& bridge);
  ~ActuatorAdapter();

  // Publishes one control/actuator_state sample (stamp: wall clock, ns since the Unix epoch).
  bool publish(const ActuatorState& state);
  std::uint64_t frames_received() const { return frames_received_.load(); }

 private:
  explicit ActuatorAdapter(ActuatorBridge& bridge) : bridge_(bridge) {}

  ActuatorBridge& bridge_;
  std::unique_ptr<dds::Publisher<nadine::ActuatorState>> state_publisher_;
  std::unique_ptr<dds::Subscriber<nadine::AnimationFrame>> frames_;
  std::unique_ptr<dds::Subscriber<nadine::EmergencyStop>> estops_;
  std::atomic<std::uint64_t> frames_received_{0};
};

}  // namespace nadine::actuator
