#pragma once
// The timeline: layers evaluated bottom to top every tick, each with a layer weight (cross-faded
// with smoothstep), a per-channel weight (its mask) and a per-channel blend mode
// (expression.md §5.2):
//   override  v = v_below + w·(x − v_below)
//   additive  v = v_below + w·x          (x authored as a delta from the reference pose)
//   minimum   v = v_below + w·(min(v_below, x) − v_below)   (blink: never lets a layer below hold
//                                                            the eyes open)
// After the last layer every channel is clamped to its rig range (NaN becomes neutral).
#include <cstdint>
#include <string>
#include <vector>

#include "nadine/animation/motion.h"
#include "nadine/animation/rig.h"

namespace nadine::animation {

enum class BlendMode : std::uint8_t { kOverride, kAdditive, kMinimum };

// What one component produced this tick. Channels with weight 0 are untouched by the layer.
struct LayerPose {
  std::vector<float> value;
  std::vector<float> weight;
  std::vector<BlendMode> mode;

  explicit LayerPose(std::size_t channels = 0, BlendMode default_mode = BlendMode::kOverride)
      : value(channels, 0.0f), weight(channels, 0.0f), mode(channels, default_mode) {}
  void clear() {
    std::fill(value.begin(), value.end(), 0.0f);
    std::fill(weight.begin(), weight.end(), 0.0f);
  }
  void set(int channel, float v, float w, BlendMode m) {
    if (channel < 0) return;
    value[static_cast<std::size_t>(channel)] = v;
    weight[static_cast<std::size_t>(channel)] = w;
    mode[static_cast<std::size_t>(channel)] = m;
  }
};

// Applies one layer onto `values` with an extra layer weight (the cross-fade).
void blend_layer(std::vector<float>& values, const LayerPose& layer, float layer_weight);

// Clamps every channel to its rig range; non-finite values become neutral.
void clamp_to_rig(std::vector<float>& values, const Rig& rig);

// Layer priorities (expression.md §5.2).
enum class LayerId : std::uint8_t { kBase, kIdle, kGesture, kGaze, kExpression, kLipSync, kBlink, kSafety };
constexpr int kLayerCount = 8;
const char* layer_name(LayerId id);

class Timeline {
 public:
  explicit Timeline(const Rig& rig);

  LayerPose& layer(LayerId id) { return layers_[static_cast<int>(id)]; }
  // Cross-fades a layer's weight to `target` over `duration` (smoothstep).
  void fade_layer(LayerId id, double target, Nanos duration, Nanos now);
  double layer_weight(LayerId id, Nanos now) const { return weights_[static_cast<int>(id)].value(now); }

  // Blends base → safety into `out` (resized to the rig) and clamps.
  void evaluate(Nanos now, std::vector<float>& out) const;

 private:
  const Rig& rig_;
  std::vector<float> neutral_;
  std::vector<LayerPose> layers_;
  std::vector<Fade> weights_;
};

}  // namespace nadine::animation
