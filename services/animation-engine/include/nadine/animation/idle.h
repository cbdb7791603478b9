#pragma once
// Idle life (expression.md §5.5): breathing and micro head drift on the idle layer (additive), and
// blinks on the blink layer (lid = min(lid from below, lid of the blink)). Blink intervals are
// seeded log-normal draws with the mean of the current rate: 26/min in conversation, 17/min at
// rest (Bentivoglio et al. 1997). Closing is faster than opening (separate durations). Breathing
// rate and amplitude scale with arousal.
#include <cmath>
#include <cstdint>
#include <random>

#include "nadine/animation/motion.h"
#include "nadine/animation/rig.h"
#include "nadine/animation/timeline.h"

namespace nadine::animation {

struct IdleConfig {
  double breathing_rate_bpm = 15.0;        // at arousal 0 (12–20 at rest)
  double breathing_arousal_gain = 0.3;     // rate and amplitude × (1 + gain·arousal)
  double breathing_torso_amplitude = 0.04; // normalised torso_lean swing
  double breathing_head_amplitude = 0.015; // normalised head_pitch swing
  double micro_amplitude = 0.006;          // head drift standard deviation (normalised)
  double micro_time_constant_s = 1.5;      // Ornstein–Uhlenbeck relaxation time
  double blink_rate_conversation_per_min = 26.0;
  double blink_rate_rest_per_min = 17.0;
  double blink_rate_concentrating_per_min = 4.5;
  double blink_interval_sigma = 0.5;       // log-normal shape
  double blink_min_interval_ms = 250.0;
  double blink_close_ms = 60.0;
  double blink_hold_ms = 30.0;
  double blink_open_ms = 110.0;
};

enum class BlinkContext : std::uint8_t { kConversation, kRest, kConcentrating };

class Idle {
 public:
  Idle(const Rig& rig, IdleConfig config, std::uint64_t seed);

  void set_arousal(float arousal) { arousal_ = std::isfinite(arousal) ? std::clamp(arousal, -1.0f, 1.0f) : 0.0f; }
  void set_context(BlinkContext context) { context_ = context; }
  // Blinks now unless one is running (gaze shifts ask for this).
  void request_blink(Nanos now);

  void update(Nanos now, double dt_s, LayerPose& idle_layer, LayerPose& blink_layer);

  std::uint64_t blink_count() const { return blinks_; }
  double rate_per_min(BlinkContext context) const;

 private:
  void schedule_next(Nanos from);
  double closure(Nanos now) const;

  const Rig& rig_;
  IdleConfig config_;
  std::mt19937_64 rng_;
  int torso_ = -1, head_pitch_ = -1, head_yaw_ = -1, head_roll_ = -1, lid_left_ = -1, lid_right_ = -1;
  float arousal_ = 0.0f;
  BlinkContext context_ = BlinkContext::kRest;
  double phase_ = 0.0;
  double drift_[3] = {0, 0, 0};
  bool started_ = false;
  Nanos next_blink_ = 0;
  Nanos blink_start_ = -1;
  std::uint64_t blinks_ = 0;
};

}  // namespace nadine::animation
