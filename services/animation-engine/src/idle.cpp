#include "nadine/animation/idle.h"

#include <algorithm>
#include <cmath>

namespace nadine::animation {

Idle::Idle(const Rig& rig, IdleConfig config, std::uint64_t seed) : rig_(rig), config_(config), rng_(seed) {
  torso_ = rig.index_of("torso_lean");
  head_pitch_ = rig.index_of("head_pitch");
  head_yaw_ = rig.index_of("head_yaw");
  head_roll_ = rig.index_of("head_roll");
  lid_left_ = rig.index_of("lid_left");
  lid_right_ = rig.index_of("lid_right");
}

double Idle::rate_per_min(BlinkContext context) const {
  switch (context) {
    case BlinkContext::kConversation: return config_.blink_rate_conversation_per_min;
    case BlinkContext::kRest: return config_.blink_rate_rest_per_min;
    case BlinkContext::kConcentrating: return config_.blink_rate_concentrating_per_min;
  }
  return config_.blink_rate_rest_per_min;
}

void Idle::schedule_next(Nanos from) {
  const double mean_s = 60.0 / std::max(rate_per_min(context_), 0.1);
  const double s = lognormal_with_mean(rng_, mean_s, config_.blink_interval_sigma, config_.blink_min_interval_ms / 1000.0, mean_s * 6.0);
  next_blink_ = from + seconds_to_nanos(s);
}

void Idle::request_blink(Nanos now) {
  const double length_ms = config_.blink_close_ms + config_.blink_hold_ms + config_.blink_open_ms;
  if (blink_start_ >= 0 && to_millis(now - blink_start_) < length_ms + config_.blink_min_interval_ms) return;
  blink_start_ = now;
  ++blinks_;
  schedule_next(now);
}

double Idle::closure(Nanos now) const {
  if (blink_start_ < 0) return 0.0;
  const double t = to_millis(now - blink_start_);
  if (t < 0) return 0.0;
  if (t < config_.blink_close_ms) return smoothstep(t / config_.blink_close_ms);
  const double opening_at = config_.blink_close_ms + config_.blink_hold_ms;
  if (t < opening_at) return 1.0;
  if (t < opening_at + config_.blink_open_ms) return 1.0 - smoothstep((t - opening_at) / config_.blink_open_ms);
  return 0.0;
}

void Idle::update(Nanos now, double dt_s, LayerPose& idle_layer, LayerPose& blink_layer) {
  if (!started_) {
    started_ = true;
    schedule_next(now);
  }
  if (now >= next_blink_) request_blink(now);

  // Breathing: a phase so that rate changes never jump the pose.
  const double scale = std::max(0.2, 1.0 + config_.breathing_arousal_gain * arousal_);
  phase_ = std::fmod(phase_ + 2.0 * M_PI * (config_.breathing_rate_bpm / 60.0) * scale * dt_s, 2.0 * M_PI);
  const double breath = std::sin(phase_);
  idle_layer.set(torso_, static_cast<float>(config_.breathing_torso_amplitude * scale * breath), 1.0f, BlendMode::kAdditive);

  // Micro drift: an Ornstein–Uhlenbeck process per head axis (stationary sd = micro_amplitude).
  std::normal_distribution<double> noise(0.0, 1.0);
  const double tau = std::max(config_.micro_time_constant_s, 0.05);
  const double sigma = config_.micro_amplitude * std::sqrt(2.0 / tau);
  for (double& d : drift_) d += -d * dt_s / tau + sigma * std::sqrt(std::max(dt_s, 0.0)) * noise(rng_);
  idle_layer.set(head_yaw_, static_cast<float>(drift_[0]), 1.0f, BlendMode::kAdditive);
  idle_layer.set(head_pitch_, static_cast<float>(drift_[1] + config_.breathing_head_amplitude * scale * std::sin(phase_ - 0.6)),
                 1.0f, BlendMode::kAdditive);
  idle_layer.set(head_roll_, static_cast<float>(drift_[2]), 1.0f, BlendMode::kAdditive);

  // Blink: the lid value of the blink itself; the min rule closes whatever the face holds.
  const double c = closure(now);
  for (int lid : {lid_left_, lid_right_}) {
    if (lid < 0) continue;
    const float open = rig_.channels[static_cast<std::size_t>(lid)].max;
    const float closed = rig_.channels[static_cast<std::size_t>(lid)].min;
    blink_layer.set(lid, static_cast<float>(open + (closed - open) * c), 1.0f, BlendMode::kMinimum);
  }
}

}  // namespace nadine::animation
