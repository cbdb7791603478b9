#include "nadine/animation/lip_sync.h"

#include <algorithm>
#include <set>

namespace nadine::animation {

LipSync::LipSync(const Rig& rig, LipSyncConfig config) : rig_(rig), config_(config) {
  std::set<int> channels;
  for (const auto& pose : rig.viseme_poses) {
    for (const auto& [index, value] : pose) channels.insert(index);
  }
  mouth_channels_.assign(channels.begin(), channels.end());
  const int jaw = rig.index_of("jaw_open");
  for (std::size_t s = 0; s < mouth_channels_.size(); ++s) {
    if (mouth_channels_[s] == jaw) jaw_slot_ = static_cast<int>(s);
  }
  viseme_pose_.assign(kVisemeCount, std::vector<float>(mouth_channels_.size()));
  for (int v = 0; v < kVisemeCount; ++v) {
    for (std::size_t s = 0; s < mouth_channels_.size(); ++s) {
      float value = rig.channels[static_cast<std::size_t>(mouth_channels_[s])].neutral;
      for (const auto& [index, pose_value] : rig.viseme_poses[static_cast<std::size_t>(v)]) {
        if (index == mouth_channels_[s]) value = pose_value;
      }
      viseme_pose_[static_cast<std::size_t>(v)][s] = value;
    }
  }
  jaw_.resize(mouth_channels_.size());
  lips_.resize(mouth_channels_.size());
  for (std::size_t s = 0; s < mouth_channels_.size(); ++s) {
    jaw_[s].reset(viseme_pose_[0][s]);
    lips_[s] = viseme_pose_[0][s];
  }
}

void LipSync::start(std::shared_ptr<const VisemeTimeline> timeline, Nanos audio_anchor, Nanos now) {
  timeline_ = std::move(timeline);
  anchor_ = audio_anchor;
  cursor_ = 0;
  current_index_ = -1;
  last_audio_ms_ = -1e9;
  if (weight_.target() < 1.0 || !weight_.done(now)) weight_.start(1.0, millis(60), now);
}

void LipSync::finish(Nanos now) {
  timeline_.reset();
  weight_.start(0.0, static_cast<Nanos>(config_.release_ms * 1e6), now);
}

void LipSync::interrupt(Nanos now) {
  timeline_.reset();
  closure_until_ = 0;
  weight_.start(0.0, static_cast<Nanos>(config_.interrupt_fade_ms * 1e6), now);
}

const VisemeKey* LipSync::current_key() const {
  if (!timeline_ || current_index_ < 0) return nullptr;
  return &timeline_->keys[static_cast<std::size_t>(current_index_)];
}

std::vector<float> LipSync::pose_for(const VisemeKey* key) const {
  const auto& rest = viseme_pose_[0];
  if (key == nullptr) return rest;
  const auto& pose = viseme_pose_[static_cast<std::size_t>(key->viseme)];
  std::vector<float> out(pose.size());
  for (std::size_t s = 0; s < pose.size(); ++s) out[s] = rest[s] + key->weight * (pose[s] - rest[s]);
  return out;
}

void LipSync::update(Nanos now, double dt_s, LayerPose& out) {
  const VisemeKey* key = nullptr;
  const VisemeKey* ahead = nullptr;
  bool closure_started = false;
  if (timeline_) {
    const double audio_ms = to_millis(now - anchor_) + rig_.lip_lead_ms;
    // Find bilabials that began since the last tick, even those shorter than a tick.
    const auto& keys = timeline_->keys;
    for (std::size_t i = static_cast<std::size_t>(std::max(cursor_, 0)); i < keys.size() && keys[i].start_ms <= audio_ms; ++i) {
      if (keys[i].start_ms > last_audio_ms_ && keys[i].viseme == Viseme::kPP) {
        const double remaining = std::max(keys[i].end_ms - std::max(keys[i].start_ms, audio_ms), 0.0);
        const double hold = std::max(remaining, config_.min_closure_ms - std::max(audio_ms - keys[i].start_ms, 0.0));
        closure_until_ = std::max(closure_until_, now + static_cast<Nanos>(std::max(hold, 0.0) * 1e6));
        closure_started = true;
      }
    }
    current_index_ = timeline_->index_at(audio_ms, cursor_);
    if (current_index_ >= 0) cursor_ = current_index_;
    key = current_index_ >= 0 ? &keys[static_cast<std::size_t>(current_index_)] : nullptr;
    const int ahead_index = timeline_->index_at(audio_ms + config_.anticipation_ms, cursor_);
    ahead = ahead_index >= 0 ? &keys[static_cast<std::size_t>(ahead_index)] : nullptr;
    last_audio_ms_ = audio_ms;
  } else {
    current_index_ = -1;
  }
  current_viseme_ = key ? key->viseme : Viseme::kSil;

  const bool closing = timeline_ && (now < closure_until_ || closure_started);
  const bool dominant = key && (key->viseme == Viseme::kPP || key->viseme == Viseme::kFF);
  std::vector<float> target;
  if (closing) {
    target = viseme_pose_[static_cast<std::size_t>(Viseme::kPP)];
  } else if (dominant) {
    target = pose_for(key);
  } else {
    // Anticipate unless the pose ahead is a dominant consonant we have not reached yet: the lips
    // close on time by the closure rule, not by drifting early.
    const VisemeKey* aim = ahead ? ahead : key;
    target = pose_for(aim);
  }

  const double jaw_tc = config_.jaw_time_constant_ms / 1000.0;
  const double lip_tc = config_.lip_time_constant_ms / 1000.0;
  const float weight = static_cast<float>(weight_.value(now));
  for (std::size_t s = 0; s < mouth_channels_.size(); ++s) {
    double v;
    if (closing || dominant) {
      v = target[s];
      jaw_[s].reset(v);
      lips_[s] = v;
    } else if (static_cast<int>(s) == jaw_slot_) {
      v = jaw_[s].step(target[s], dt_s, jaw_tc);
      lips_[s] = v;
    } else {
      lips_[s] = exp_smooth(lips_[s], target[s], dt_s, lip_tc);
      v = lips_[s];
      jaw_[s].reset(v);
    }
    out.set(mouth_channels_[s], static_cast<float>(v), weight, BlendMode::kOverride);
  }
}

}  // namespace nadine::animation
