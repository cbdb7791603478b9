#include "nadine/actuator/motion_supervisor.h"

#include <algorithm>
#include <cmath>

namespace nadine::actuator {

const char* to_string(MotionMode mode) {
  switch (mode) {
    case MotionMode::kOff:
      return "off";
    case MotionMode::kActivating:
      return "activating";
    case MotionMode::kFollowing:
      return "following";
    case MotionMode::kHolding:
      return "holding";
    case MotionMode::kSafePose:
      return "safe_pose";
    case MotionMode::kEstopHold:
      return "estop_hold";
    case MotionMode::kEstopRelax:
      return "estop_relax";
    case MotionMode::kAwaitEnable:
      return "await_enable";
    case MotionMode::kDeactivating:
      return "deactivating";
  }
  return "?";
}

MotionSupervisor::MotionSupervisor(const RigConfig& rig, const BridgeConfig& config, const Clock& clock)
    : rig_(rig), config_(config), clock_(clock), dt_(1.0 / config.tick_hz) {
  limiters_.reserve(rig_.joints.size());
  for (const JointConfig& j : rig_.joints) {
    limiters_.emplace_back(JointLimits{j.lower(), j.upper(), j.max_velocity, j.max_acceleration}, dt_, j.safe);
  }
  frame_targets_.assign(rig_.joints.size(), 0.0);
  hold_targets_.assign(rig_.joints.size(), 0.0);
  commands_.resize(rig_.joints.size());
  for (std::size_t i = 0; i < rig_.joints.size(); ++i) {
    commands_[i].commanded = limiters_[i].position();
    commands_[i].target = limiters_[i].position();
    commands_[i].device = rig_.joints[i].to_device(commands_[i].commanded);
  }
}

void MotionSupervisor::activate(const std::vector<double>& positions) {
  for (std::size_t i = 0; i < limiters_.size(); ++i) {
    const double p = i < positions.size() && std::isfinite(positions[i]) ? positions[i] : rig_.joints[i].safe;
    limiters_[i].reset(p);
    frame_targets_[i] = 0.0;
  }
  have_frame_ = false;
  frames_lost_ = false;
  deactivating_ = false;
  last_frame_at_ = clock_.now();
  mode_since_ = last_frame_at_;
  mode_ = MotionMode::kActivating;
}

void MotionSupervisor::deactivate() {
  if (mode_ == MotionMode::kOff) return;
  if (estop_latched_) {
    // No motion under an e-stop, not even the ramp to the safe pose: power off where it stands.
    mode_ = MotionMode::kOff;
    return;
  }
  deactivating_ = true;
  deactivate_started_ = clock_.now();
  mode_ = MotionMode::kDeactivating;
}

int MotionSupervisor::channel_index(const std::string& name) {
  for (const auto& [n, i] : channel_cache_) {
    if (n == name) return i;
  }
  const int index = rig_.find_joint(name);
  if (channel_cache_.size() < 4 * rig_.joints.size() + 64) channel_cache_.emplace_back(name, index);
  if (index < 0 && std::find(unknown_names_.begin(), unknown_names_.end(), name) == unknown_names_.end() &&
      unknown_names_.size() < 64) {
    unknown_names_.push_back(name);
    ++stats_.unknown_channels;
  }
  return index;
}

FrameVerdict MotionSupervisor::on_frame(const AnimationFrame& frame) {
  if (mode_ == MotionMode::kOff || mode_ == MotionMode::kDeactivating) {
    ++stats_.frames_ignored;
    return FrameVerdict::kIgnoredInactive;
  }
  if (estop_latched_) {
    ++stats_.frames_ignored;
    return FrameVerdict::kIgnoredEstop;
  }
  const Nanos now = clock_.now();
  // A stale stream may be followed by a restarted publisher counting from 0 again.
  const bool stream_stale = now - last_frame_at_ > millis(config_.hold_after_ms);
  if (have_frame_ && frame.seq <= last_seq_ && !stream_stale) {
    ++stats_.frames_out_of_order;
    return FrameVerdict::kOutOfOrder;
  }
  for (const ChannelValue& c : frame.channels) {
    const int j = channel_index(c.name);
    if (j < 0) continue;
    if (!std::isfinite(c.value)) {
      ++stats_.values_rejected;
      continue;
    }
    frame_targets_[static_cast<std::size_t>(j)] = c.value;
  }
  have_frame_ = true;
  last_seq_ = frame.seq;
  last_frame_at_ = now;
  ++stats_.frames_accepted;
  if (enable_pending_ && config_.estop_resume == "fresh_frame") enable_motion();
  return FrameVerdict::kAccepted;
}

void MotionSupervisor::hold_here() {
  for (std::size_t i = 0; i < limiters_.size(); ++i) hold_targets_[i] = limiters_[i].stopping_point();
}

void MotionSupervisor::on_estop(const EmergencyStop& estop) {
  if (estop.engaged) {
    if (!estop_latched_) {
      estop_latched_ = true;
      enable_pending_ = false;
      estop_reason_ = estop.reason.empty() ? "engaged" : estop.reason;
      hold_here();
      if (mode_ != MotionMode::kOff) {
        mode_ = config_.estop_mode == "relax" ? MotionMode::kEstopRelax : MotionMode::kEstopHold;
      }
    }
    return;
  }
  if (!estop_latched_) return;
  estop_latched_ = false;
  enable_pending_ = true;
  // Motion resumes from the last commanded value once enabled (relax left the limiters at rest).
  hold_here();
  if (mode_ != MotionMode::kOff) mode_ = MotionMode::kAwaitEnable;
}

bool MotionSupervisor::enable_motion() {
  if (!enable_pending_ || estop_latched_) return false;
  enable_pending_ = false;
  if (mode_ == MotionMode::kAwaitEnable) mode_ = have_frame_ ? MotionMode::kFollowing : MotionMode::kActivating;
  return true;
}

void MotionSupervisor::step_all(const std::vector<double>& targets, double cap, bool powered) {
  for (std::size_t i = 0; i < limiters_.size(); ++i) {
    JointCommand& c = commands_[i];
    if (powered) {
      const LimiterStep s = limiters_[i].step(targets[i], cap);
      c.target = s.target;
      c.commanded = s.commanded;
      c.limited = s.limited;
    } else {
      limiters_[i].reset(limiters_[i].position());
      c.target = limiters_[i].position();
      c.commanded = limiters_[i].position();
      c.limited = false;
    }
    c.powered = powered;
    c.device = rig_.joints[i].to_device(c.commanded);
  }
}

const std::vector<JointCommand>& MotionSupervisor::tick() {
  const Nanos now = clock_.now();
  if (mode_ == MotionMode::kOff) {
    step_all(hold_targets_, 0.0, false);
    return commands_;
  }
  if (estop_latched_) {
    if (config_.estop_mode == "relax") {
      mode_ = MotionMode::kEstopRelax;
      step_all(hold_targets_, 0.0, false);
    } else {
      mode_ = MotionMode::kEstopHold;
      step_all(hold_targets_, JointLimiter::kNoCap, true);
    }
    return commands_;
  }
  if (mode_ == MotionMode::kDeactivating) {
    std::vector<double> safe(rig_.joints.size());
    for (std::size_t i = 0; i < safe.size(); ++i) safe[i] = rig_.joints[i].safe;
    step_all(safe, config_.safe_velocity, true);
    if (at_safe_pose() || now - deactivate_started_ > millis(config_.deactivate_timeout_ms)) {
      mode_ = MotionMode::kOff;
      deactivating_ = false;
      for (JointCommand& c : commands_) c.powered = false;
    }
    return commands_;
  }
  if (enable_pending_) {
    mode_ = MotionMode::kAwaitEnable;
    step_all(hold_targets_, JointLimiter::kNoCap, true);
    return commands_;
  }

  const Nanos age = now - last_frame_at_;
  if (age > millis(config_.safe_after_ms)) {
    mode_ = MotionMode::kSafePose;
    frames_lost_ = true;
    std::vector<double> safe(rig_.joints.size());
    for (std::size_t i = 0; i < safe.size(); ++i) safe[i] = rig_.joints[i].safe;
    step_all(safe, config_.safe_velocity, true);
  } else if (have_frame_ && age > millis(config_.hold_after_ms)) {
    if (mode_ != MotionMode::kHolding) hold_here();
    mode_ = MotionMode::kHolding;
    step_all(hold_targets_, JointLimiter::kNoCap, true);
  } else if (have_frame_) {
    mode_ = MotionMode::kFollowing;
    frames_lost_ = false;
    step_all(frame_targets_, JointLimiter::kNoCap, true);
  } else {
    mode_ = MotionMode::kActivating;
    std::vector<double> neutral(rig_.joints.size(), 0.0);
    step_all(neutral, config_.safe_velocity, true);
  }
  return commands_;
}

bool MotionSupervisor::at_safe_pose(double tolerance) const {
  for (std::size_t i = 0; i < limiters_.size(); ++i) {
    const JointConfig& j = rig_.joints[i];
    const double safe = std::min(std::max(j.safe, j.lower()), j.upper());
    if (std::abs(limiters_[i].position() - safe) > tolerance || std::abs(limiters_[i].velocity()) > tolerance) {
      return false;
    }
  }
  return true;
}

std::vector<std::string> MotionSupervisor::faults() const {
  std::vector<std::string> out;
  if (frames_lost_) out.push_back(have_frame_ ? "frames_lost" : "no_frames");
  if (estop_latched_) out.push_back("estop: " + estop_reason_);
  if (enable_pending_) out.push_back("estop_released: awaiting motion enable");
  return out;
}

}  // namespace nadine::actuator
