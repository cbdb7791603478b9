#include "nadine/animation/timeline.h"

#include <algorithm>
#include <cmath>

namespace nadine::animation {

void blend_layer(std::vector<float>& values, const LayerPose& layer, float layer_weight) {
  if (layer_weight <= 0.0f) return;
  const std::size_t n = std::min(values.size(), layer.value.size());
  for (std::size_t i = 0; i < n; ++i) {
    const float w = std::clamp(layer.weight[i], 0.0f, 1.0f) * layer_weight;
    if (w <= 0.0f) continue;
    const float below = values[i];
    const float x = layer.value[i];
    if (!std::isfinite(x)) continue;  // a broken layer value never reaches the frame
    switch (layer.mode[i]) {
      case BlendMode::kOverride:
        values[i] = below + w * (x - below);
        break;
      case BlendMode::kAdditive:
        values[i] = below + w * x;
        break;
      case BlendMode::kMinimum:
        values[i] = below + w * (std::min(below, x) - below);
        break;
    }
  }
}

void clamp_to_rig(std::vector<float>& values, const Rig& rig) {
  for (std::size_t i = 0; i < values.size() && i < rig.channels.size(); ++i) {
    values[i] = rig.channels[i].clamp(values[i]);
  }
}

const char* layer_name(LayerId id) {
  static constexpr const char* kNames[kLayerCount] = {"base", "idle", "gesture", "gaze",
                                                      "expression", "lip_sync", "blink", "safety"};
  return kNames[static_cast<int>(id)];
}

Timeline::Timeline(const Rig& rig)
    : rig_(rig), neutral_(rig.neutral_pose()), layers_(kLayerCount, LayerPose(rig.size())),
      weights_(kLayerCount, Fade(1.0)) {
  // The base pose is the rig's neutral, absolute on every channel.
  LayerPose& base = layer(LayerId::kBase);
  const auto neutral = rig.neutral_pose();
  for (std::size_t i = 0; i < neutral.size(); ++i) base.set(static_cast<int>(i), neutral[i], 1.0f, BlendMode::kOverride);
  weights_[static_cast<int>(LayerId::kSafety)].set(0.0);
}

void Timeline::fade_layer(LayerId id, double target, Nanos duration, Nanos now) {
  weights_[static_cast<int>(id)].start(std::clamp(target, 0.0, 1.0), duration, now);
}

void Timeline::evaluate(Nanos now, std::vector<float>& out) const {
  out.assign(neutral_.begin(), neutral_.end());
  for (int i = 0; i < kLayerCount; ++i) {
    blend_layer(out, layers_[static_cast<std::size_t>(i)], static_cast<float>(weights_[static_cast<std::size_t>(i)].value(now)));
  }
  clamp_to_rig(out, rig_);
}

}  // namespace nadine::animation
