#pragma once
// Gaze: where the robot looks, as eye channels (override) and a head contribution (additive on
// the neck), expression.md §5.6.
//
// Modes: listening (look at the user 2–7 s, short aversions 0.5–1.5 s), speaking (look away at
// the turn start, alternate 1–2 s looks with 1–3 s aversions, look at the user for the last part of
// the turn), thinking (repeated aversions up/sideways), idle scan (no user: slow fixations).
// Durations are seeded log-normal draws. Eye movements are saccades (2.2 ms/deg + 21 ms) with
// micro-saccades during fixations; the eyes lead and the head follows when the goal is more than a
// threshold away from it, covering `head_share` of the gap, with its own slower dynamics and the
// rig's velocity limit; the eyes compensate the head so the gaze stays on target.
#include <cstdint>
#include <random>

#include "nadine/animation/motion.h"
#include "nadine/animation/rig.h"
#include "nadine/animation/timeline.h"

namespace nadine::animation {

enum class AgentState : std::uint8_t { kIdle, kListening, kThinking, kSpeaking };
enum class GazeMode : std::uint8_t { kIdleScan, kListening, kSpeaking, kThinking };
const char* gaze_mode_name(GazeMode mode);

struct GazeTarget {
  bool present = false;
  float bearing_deg = 0.0f;    // + = robot's right (camera image right)
  float elevation_deg = 0.0f;  // + = up
};

struct GazeConfig {
  double lognormal_sigma = 0.4;
  double listen_look_mean_s = 3.5, listen_look_min_s = 2.0, listen_look_max_s = 7.0;
  double listen_avert_mean_s = 0.9, listen_avert_min_s = 0.5, listen_avert_max_s = 1.5;
  double speak_look_mean_s = 1.5, speak_look_min_s = 1.0, speak_look_max_s = 2.0;
  double speak_avert_mean_s = 1.8, speak_avert_min_s = 1.0, speak_avert_max_s = 3.0;
  double turn_start_avert_mean_s = 1.2;  // look away when taking the turn ("thinking")
  double turn_end_look_ms = 800.0;       // look back for the last part of the turn
  double think_avert_mean_s = 2.0, think_avert_min_s = 1.0, think_avert_max_s = 3.0;
  double avert_yaw_min_deg = 8.0, avert_yaw_max_deg = 18.0;
  double avert_pitch_min_deg = -6.0, avert_pitch_max_deg = 8.0;
  double think_pitch_min_deg = 8.0, think_pitch_max_deg = 15.0;
  double scan_yaw_deg = 25.0, scan_pitch_deg = 8.0;
  double scan_fixation_mean_s = 0.6, scan_fixation_min_s = 0.3, scan_fixation_max_s = 1.0;
  double micro_saccade_deg = 0.4, micro_interval_mean_s = 0.8;
  double saccade_ms_per_deg = 2.2, saccade_base_ms = 21.0;
  double head_threshold_yaw_deg = 15.0, head_threshold_pitch_deg = 10.0;
  double head_share = 0.75;
  double head_time_constant_ms = 180.0;
  double blink_shift_deg = 25.0, blink_shift_probability = 0.5;
};

class Gaze {
 public:
  Gaze(const Rig& rig, GazeConfig config, std::uint64_t seed);

  void set_target(const GazeTarget& target) { target_ = target; }
  void set_agent_state(AgentState state) { agent_state_ = state; }
  // The engine's own speech: speaking, and the time left in the turn when the last segment plays
  // (negative: unknown).
  void set_speech(bool speaking, double turn_remaining_ms) {
    speaking_ = speaking;
    turn_remaining_ms_ = turn_remaining_ms;
  }

  void update(Nanos now, double dt_s, LayerPose& out);

  // A large gaze shift asked for a blink since the last call.
  bool take_blink_request() {
    const bool r = blink_request_;
    blink_request_ = false;
    return r;
  }
  GazeMode mode() const { return mode_; }
  bool looking_at_user() const { return looking_; }
  double head_yaw_deg() const { return head_yaw_.value(); }
  double head_pitch_deg() const { return head_pitch_.value(); }

 private:
  void enter_mode(GazeMode mode, Nanos now);
  void next_phase(Nanos now);
  double draw(double mean, double lo, double hi);
  void aim(double yaw, double pitch, Nanos now);

  const Rig& rig_;
  GazeConfig config_;
  std::mt19937_64 rng_;
  int eye_yaw_ = -1, eye_pitch_ = -1, head_yaw_ch_ = -1, head_pitch_ch_ = -1;
  float eye_yaw_range_ = 30, eye_pitch_range_ = 20, head_yaw_range_ = 60, head_pitch_range_ = 30;
  double head_yaw_rate_ = 0, head_pitch_rate_ = 0;  // deg/s

  GazeTarget target_;
  AgentState agent_state_ = AgentState::kIdle;
  bool speaking_ = false;
  double turn_remaining_ms_ = -1;

  GazeMode mode_ = GazeMode::kIdleScan;
  bool initialised_ = false;
  bool looking_ = false;     // phase: at the user (true) or averted/scanning
  Nanos phase_end_ = 0;
  double offset_yaw_ = 0, offset_pitch_ = 0;  // aversion or scan point
  double micro_yaw_ = 0, micro_pitch_ = 0;
  Nanos next_micro_ = 0;

  // Saccade in world angles (eye + head).
  double from_yaw_ = 0, from_pitch_ = 0, to_yaw_ = 0, to_pitch_ = 0;
  Nanos saccade_start_ = 0, saccade_duration_ = 1;
  double head_goal_yaw_ = 0, head_goal_pitch_ = 0;
  CriticallyDamped head_yaw_, head_pitch_;
  bool blink_request_ = false;
};

}  // namespace nadine::animation
