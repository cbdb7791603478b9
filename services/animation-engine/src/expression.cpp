#include "nadine/animation/expression.h"

#include <algorithm>
#include <cmath>

namespace nadine::animation {
namespace {
constexpr float kFullOverrideDelta = 0.05f;
}  // namespace

Expression::Expression(const Rig& rig, ExpressionConfig config)
    : rig_(rig), config_(config), mouth_(rig.size(), false), touched_(rig.size(), false), channel_(rig.size(), Fade(0.0)) {
  for (std::size_t i = 0; i < rig.size(); ++i) {
    const auto& name = rig.channels[i].name;
    mouth_[i] = rig.channels[i].group == "mouth" || name.rfind("lip_", 0) == 0 || name == "jaw_open";
  }
  for (const auto& [au, gains] : rig.action_units) {
    for (const auto& [index, gain] : gains) touched_[static_cast<std::size_t>(index)] = true;
  }
  for (const char* name : {"lip_corner_left", "lip_corner_right", "lid_left", "lid_right"}) {
    const int i = rig.index_of(name);
    if (i >= 0) touched_[static_cast<std::size_t>(i)] = true;
  }
}

std::vector<float> Expression::emotion_deltas(const std::string& emotion, float intensity) const {
  std::vector<float> deltas(rig_.size(), 0.0f);
  const auto it = rig_.emotions.find(emotion);
  if (it == rig_.emotions.end()) return deltas;
  const float i = std::clamp(intensity, 0.0f, 1.0f);
  const float f = static_cast<float>(std::pow(i, config_.intensity_exponent));
  for (const auto& unit : it->second) {
    if (i < unit.min_intensity) continue;
    const auto au = rig_.action_units.find(unit.au);
    if (au == rig_.action_units.end()) continue;
    for (const auto& [index, gain] : au->second) deltas[static_cast<std::size_t>(index)] += gain * unit.weight * f;
  }
  return deltas;
}

std::vector<float> Expression::target_for(const AffectInput& affect, double emotion_scale) const {
  std::vector<float> target = emotion_deltas(affect.emotion, affect.intensity);
  std::vector<bool> by_emotion(rig_.size(), false);
  for (std::size_t i = 0; i < target.size(); ++i) {
    by_emotion[i] = target[i] != 0.0f;
    target[i] *= static_cast<float>(emotion_scale);
  }
  // Mood baseline, only where the emotion leaves the channel alone.
  const float pleasure = std::clamp(affect.mood.pleasure, -1.0f, 1.0f);
  const float arousal = std::clamp(affect.mood.arousal, -1.0f, 1.0f);
  for (const char* name : {"lip_corner_left", "lip_corner_right"}) {
    const int i = rig_.index_of(name);
    if (i >= 0 && !by_emotion[static_cast<std::size_t>(i)]) target[static_cast<std::size_t>(i)] = static_cast<float>(config_.mood_corner_gain) * pleasure;
  }
  for (const char* name : {"lid_left", "lid_right"}) {
    const int i = rig_.index_of(name);
    if (i >= 0 && !by_emotion[static_cast<std::size_t>(i)]) target[static_cast<std::size_t>(i)] = static_cast<float>(config_.mood_lid_gain) * arousal;
  }
  return target;
}

void Expression::retarget(Nanos now, Nanos duration, double emotion_scale) {
  const auto target = target_for(affect_, emotion_scale);
  for (std::size_t i = 0; i < channel_.size(); ++i) {
    if (std::abs(channel_[i].target() - target[i]) > 1e-6) channel_[i].start(target[i], duration, now);
  }
}

void Expression::set_affect(const AffectInput& input, Nanos now) {
  AffectInput affect = input;
  if (!std::isfinite(affect.intensity)) affect.intensity = 0.0f;
  affect.intensity = std::clamp(affect.intensity, 0.0f, 1.0f);
  if (!rig_.emotions.count(affect.emotion)) affect.emotion = "neutral";
  const bool changed = affect.emotion != emotion_;
  const bool rose = affect.intensity > intensity_ + static_cast<float>(config_.retrigger_delta);
  const bool is_neutral = affect.emotion == "neutral" || affect.intensity <= 0.0f;
  affect_ = affect;
  if (changed || rose) {
    emotion_ = affect.emotion;
    emotion_since_ = now;
    sustaining_ = false;
    const double ms = is_neutral ? config_.offset_ms : config_.onset_ms;
    retarget(now, static_cast<Nanos>(ms * 1e6), 1.0);
  } else {
    // Same emotion: follow intensity and mood changes without restarting the envelope.
    retarget(now, static_cast<Nanos>(config_.onset_ms * 1e6), sustaining_ ? config_.sustain_level : 1.0);
  }
  intensity_ = affect.intensity;
}

void Expression::update(Nanos now, LayerPose& out) {
  if (!sustaining_ && emotion_ != "neutral" && now - emotion_since_ > static_cast<Nanos>(config_.hold_max_ms * 1e6)) {
    sustaining_ = true;
    retarget(now, static_cast<Nanos>(config_.offset_ms * 1e6), config_.sustain_level);
  }
  for (std::size_t i = 0; i < channel_.size(); ++i) {
    if (!touched_[i]) continue;
    const float delta = static_cast<float>(channel_[i].value(now));
    if (mouth_[i]) {
      out.set(static_cast<int>(i), delta, 1.0f, BlendMode::kAdditive);
    } else {
      // Override only as strongly as the face is actually driven, so a gesture's brow raise shows
      // through a neutral face while an emotion on the same channel wins.
      const float weight = std::min(1.0f, std::abs(delta) / kFullOverrideDelta);
      out.set(static_cast<int>(i), rig_.channels[i].neutral + delta, weight, BlendMode::kOverride);
    }
  }
}

}  // namespace nadine::animation
