#include "nadine/animation/gaze.h"

#include <algorithm>
#include <cmath>

namespace nadine::animation {

const char* gaze_mode_name(GazeMode mode) {
  switch (mode) {
    case GazeMode::kIdleScan: return "idle_scan";
    case GazeMode::kListening: return "listening";
    case GazeMode::kSpeaking: return "speaking";
    case GazeMode::kThinking: return "thinking";
  }
  return "?";
}

Gaze::Gaze(const Rig& rig, GazeConfig config, std::uint64_t seed) : rig_(rig), config_(config), rng_(seed) {
  auto channel = [&](const char* name, int& index, float& range, double* rate) {
    index = rig.index_of(name);
    if (index < 0) return;
    const auto& spec = rig.channels[static_cast<std::size_t>(index)];
    if (spec.range_deg > 0) range = spec.range_deg;
    if (rate) *rate = spec.max_velocity * range;
  };
  channel("eye_yaw", eye_yaw_, eye_yaw_range_, nullptr);
  channel("eye_pitch", eye_pitch_, eye_pitch_range_, nullptr);
  channel("head_yaw", head_yaw_ch_, head_yaw_range_, &head_yaw_rate_);
  channel("head_pitch", head_pitch_ch_, head_pitch_range_, &head_pitch_rate_);
}

double Gaze::draw(double mean, double lo, double hi) {
  return lognormal_with_mean(rng_, mean, config_.lognormal_sigma, lo, hi);
}

void Gaze::enter_mode(GazeMode mode, Nanos now) {
  mode_ = mode;
  switch (mode) {
    case GazeMode::kListening:
      looking_ = false;  // next_phase flips to looking
      break;
    case GazeMode::kSpeaking:
    case GazeMode::kThinking:
    case GazeMode::kIdleScan:
      looking_ = true;   // next_phase flips to an aversion / a fixation
      break;
  }
  next_phase(now);
  if (mode == GazeMode::kSpeaking) {
    // Taking the turn: a look away first.
    const double s = draw(config_.turn_start_avert_mean_s, config_.speak_avert_min_s * 0.5, config_.speak_avert_max_s);
    phase_end_ = now + seconds_to_nanos(s);
  }
}

void Gaze::next_phase(Nanos now) {
  auto avert = [&](double pitch_lo, double pitch_hi) {
    const double side = uniform(rng_, 0.0, 1.0) < 0.5 ? -1.0 : 1.0;
    offset_yaw_ = side * uniform(rng_, config_.avert_yaw_min_deg, config_.avert_yaw_max_deg);
    offset_pitch_ = uniform(rng_, pitch_lo, pitch_hi);
  };
  double duration_s = 1.0;
  switch (mode_) {
    case GazeMode::kListening:
      looking_ = !looking_;
      if (looking_) {
        duration_s = draw(config_.listen_look_mean_s, config_.listen_look_min_s, config_.listen_look_max_s);
      } else {
        avert(config_.avert_pitch_min_deg, config_.avert_pitch_max_deg);
        duration_s = draw(config_.listen_avert_mean_s, config_.listen_avert_min_s, config_.listen_avert_max_s);
      }
      break;
    case GazeMode::kSpeaking:
      looking_ = !looking_;
      if (looking_) {
        duration_s = draw(config_.speak_look_mean_s, config_.speak_look_min_s, config_.speak_look_max_s);
      } else {
        avert(config_.avert_pitch_min_deg, config_.avert_pitch_max_deg);
        duration_s = draw(config_.speak_avert_mean_s, config_.speak_avert_min_s, config_.speak_avert_max_s);
      }
      break;
    case GazeMode::kThinking:
      looking_ = false;
      avert(config_.think_pitch_min_deg, config_.think_pitch_max_deg);
      duration_s = draw(config_.think_avert_mean_s, config_.think_avert_min_s, config_.think_avert_max_s);
      break;
    case GazeMode::kIdleScan:
      looking_ = false;
      offset_yaw_ = uniform(rng_, -config_.scan_yaw_deg, config_.scan_yaw_deg);
      offset_pitch_ = uniform(rng_, -config_.scan_pitch_deg, config_.scan_pitch_deg);
      duration_s = draw(config_.scan_fixation_mean_s, config_.scan_fixation_min_s, config_.scan_fixation_max_s);
      break;
  }
  phase_end_ = now + seconds_to_nanos(duration_s);
}

void Gaze::aim(double yaw, double pitch, Nanos now) {
  if (std::abs(yaw - to_yaw_) < 0.05 && std::abs(pitch - to_pitch_) < 0.05) return;
  // Start from where the eyes point now (mid-saccade included).
  const double progress = smoothstep(static_cast<double>(now - saccade_start_) / static_cast<double>(saccade_duration_));
  const double cur_yaw = from_yaw_ + (to_yaw_ - from_yaw_) * progress;
  const double cur_pitch = from_pitch_ + (to_pitch_ - from_pitch_) * progress;
  const double amplitude = std::hypot(yaw - cur_yaw, pitch - cur_pitch);
  from_yaw_ = cur_yaw;
  from_pitch_ = cur_pitch;
  to_yaw_ = yaw;
  to_pitch_ = pitch;
  saccade_start_ = now;
  saccade_duration_ = std::max<Nanos>(millis(1), static_cast<Nanos>((config_.saccade_ms_per_deg * amplitude + config_.saccade_base_ms) * 1e6));
  if (amplitude >= config_.blink_shift_deg && uniform(rng_, 0.0, 1.0) < config_.blink_shift_probability) blink_request_ = true;
  // The head follows when the goal is far from where the head is heading.
  if (std::abs(yaw - head_goal_yaw_) > config_.head_threshold_yaw_deg) {
    head_goal_yaw_ += config_.head_share * (yaw - head_goal_yaw_);
  }
  if (std::abs(pitch - head_goal_pitch_) > config_.head_threshold_pitch_deg) {
    head_goal_pitch_ += config_.head_share * (pitch - head_goal_pitch_);
  }
  head_goal_yaw_ = std::clamp(head_goal_yaw_, -static_cast<double>(head_yaw_range_), static_cast<double>(head_yaw_range_));
  head_goal_pitch_ = std::clamp(head_goal_pitch_, -static_cast<double>(head_pitch_range_), static_cast<double>(head_pitch_range_));
}

void Gaze::update(Nanos now, double dt_s, LayerPose& out) {
  GazeMode wanted = GazeMode::kIdleScan;
  if (speaking_) {
    wanted = GazeMode::kSpeaking;
  } else if (agent_state_ == AgentState::kThinking) {
    wanted = GazeMode::kThinking;
  } else if (target_.present) {
    wanted = GazeMode::kListening;
  }
  if (!initialised_ || wanted != mode_) {
    initialised_ = true;
    enter_mode(wanted, now);
  } else if (now >= phase_end_) {
    next_phase(now);
  }
  // The end of a turn is for direct gaze.
  const bool turn_end = mode_ == GazeMode::kSpeaking && turn_remaining_ms_ >= 0 && turn_remaining_ms_ <= config_.turn_end_look_ms;
  if (turn_end) looking_ = true;

  const double base_yaw = target_.present ? target_.bearing_deg : 0.0;
  const double base_pitch = target_.present ? target_.elevation_deg : 0.0;
  double goal_yaw, goal_pitch;
  if (mode_ == GazeMode::kIdleScan) {
    goal_yaw = offset_yaw_;
    goal_pitch = offset_pitch_;
  } else if (looking_) {
    if (now >= next_micro_) {
      const double angle = uniform(rng_, 0.0, 2.0 * M_PI);
      const double radius = config_.micro_saccade_deg * std::sqrt(uniform(rng_, 0.0, 1.0));
      micro_yaw_ = radius * std::cos(angle);
      micro_pitch_ = radius * std::sin(angle);
      next_micro_ = now + seconds_to_nanos(draw(config_.micro_interval_mean_s, 0.2, 3.0));
    }
    goal_yaw = base_yaw + micro_yaw_;
    goal_pitch = base_pitch + micro_pitch_;
  } else {
    goal_yaw = base_yaw + offset_yaw_;
    goal_pitch = base_pitch + offset_pitch_;
  }
  aim(goal_yaw, goal_pitch, now);

  // Head: critically damped toward its goal, within the rig's velocity limit.
  const double tc = config_.head_time_constant_ms / 1000.0;
  const double prev_yaw = head_yaw_.value(), prev_pitch = head_pitch_.value();
  double hy = head_yaw_.step(head_goal_yaw_, dt_s, tc);
  double hp = head_pitch_.step(head_goal_pitch_, dt_s, tc);
  if (head_yaw_rate_ > 0 && std::abs(hy - prev_yaw) > head_yaw_rate_ * dt_s) {
    hy = rate_limit(prev_yaw, hy, head_yaw_rate_, dt_s);
    head_yaw_.reset(hy);
  }
  if (head_pitch_rate_ > 0 && std::abs(hp - prev_pitch) > head_pitch_rate_ * dt_s) {
    hp = rate_limit(prev_pitch, hp, head_pitch_rate_, dt_s);
    head_pitch_.reset(hp);
  }

  // Eyes: the saccade in world angles minus the head.
  const double progress = smoothstep(static_cast<double>(now - saccade_start_) / static_cast<double>(saccade_duration_));
  const double world_yaw = from_yaw_ + (to_yaw_ - from_yaw_) * progress;
  const double world_pitch = from_pitch_ + (to_pitch_ - from_pitch_) * progress;
  const double eye_yaw = std::clamp(world_yaw - hy, -static_cast<double>(eye_yaw_range_), static_cast<double>(eye_yaw_range_));
  const double eye_pitch = std::clamp(world_pitch - hp, -static_cast<double>(eye_pitch_range_), static_cast<double>(eye_pitch_range_));

  out.set(eye_yaw_, static_cast<float>(eye_yaw / eye_yaw_range_), 1.0f, BlendMode::kOverride);
  out.set(eye_pitch_, static_cast<float>(eye_pitch / eye_pitch_range_), 1.0f, BlendMode::kOverride);
  out.set(head_yaw_ch_, static_cast<float>(hy / head_yaw_range_), 1.0f, BlendMode::kAdditive);
  out.set(head_pitch_ch_, static_cast<float>(hp / head_pitch_range_), 1.0f, BlendMode::kAdditive);
}

}  // namespace nadine::animation
