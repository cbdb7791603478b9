#include "actuator_adapter.h"

#include "nadine/common/clock.h"
#include "nadine/dds/topics.h"

namespace nadine::actuator {

const char* state_label(const ActuatorState& state) {
  if (state.lifecycle != LifecycleState::kActive) return to_string(state.lifecycle);
  switch (state.mode) {
    case MotionMode::kFollowing:
      return "active";
    case MotionMode::kHolding:
      return "stale";
    case MotionMode::kEstopHold:
    case MotionMode::kEstopRelax:
      return "estop";
    default:
      return to_string(state.mode);  // activating, safe_pose, await_enable, deactivating, off
  }
}

ActuatorAdapter::~ActuatorAdapter() {
  // Subscribers first: their callbacks call into the bridge.
  frames_.reset();
  estops_.reset();
}

Result<std::unique_ptr<ActuatorAdapter>> ActuatorAdapter::create(std::shared_ptr<dds::Participant> participant,
                                                                 ActuatorBridge& bridge) {
  std::unique_ptr<ActuatorAdapter> self(new ActuatorAdapter(bridge));
  ActuatorAdapter* raw = self.get();
  auto publisher = dds::Publisher<nadine::ActuatorState>::create(participant, dds::topics::kActuatorState);
  if (!publisher) return publisher.error();
  self->state_publisher_ = std::move(publisher).value();

  auto frames = dds::Subscriber<nadine::AnimationFrame>::create(
      participant, dds::topics::kAnimationFrame, [raw](const nadine::AnimationFrame& in) {
        AnimationFrame frame;
        frame.seq = in.seq();
        frame.stamp = in.stamp();
        frame.channels.reserve(in.channels().size());
        for (const nadine::Channel& c : in.channels()) {
          frame.channels.push_back(ChannelValue{c.name().to_string(), static_cast<double>(c.value())});
        }
        raw->frames_received_.fetch_add(1);
        raw->bridge_.on_frame(frame);
      });
  if (!frames) return frames.error();
  self->frames_ = std::move(frames).value();

  auto estops = dds::Subscriber<nadine::EmergencyStop>::create(
      participant, dds::topics::kEmergencyStop, [raw](const nadine::EmergencyStop& in) {
        raw->bridge_.on_estop(EmergencyStop{in.engaged(), in.reason(), in.stamp()});
      });
  if (!estops) return estops.error();
  self->estops_ = std::move(estops).value();
  return self;
}

bool ActuatorAdapter::publish(const ActuatorState& state) {
  nadine::ActuatorState out;
  out.stamp(wall_clock_now());
  out.state(state_label(state));
  out.joints().reserve(state.joints.size());
  for (const JointState& j : state.joints) {
    nadine::JointState js;
    js.name(j.name);
    js.target(static_cast<float>(j.target));
    js.commanded(static_cast<float>(j.commanded));
    js.measured(static_cast<float>(j.measured));
    js.limited(j.limited);
    out.joints().push_back(js);
  }
  out.faults(state.faults);
  return state_publisher_->write(out);
}

}  // namespace nadine::actuator
