#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "nadine/animation/timeline.h"
#include "test_support.h"

using namespace nadine::animation;

TEST_CASE("override blends toward the layer value by its weight") {
  std::vector<float> v{0.2f};
  LayerPose layer(1);
  layer.set(0, 1.0f, 0.5f, BlendMode::kOverride);
  blend_layer(v, layer, 1.0f);
  CHECK(v[0] == Approx(0.6f));
  blend_layer(v, layer, 0.0f);  // a faded-out layer changes nothing
  CHECK(v[0] == Approx(0.6f));
}

TEST_CASE("additive adds the weighted delta") {
  std::vector<float> v{0.2f};
  LayerPose layer(1);
  layer.set(0, 0.3f, 0.5f, BlendMode::kAdditive);
  blend_layer(v, layer, 1.0f);
  CHECK(v[0] == Approx(0.35f));
}

TEST_CASE("the blink minimum closes eyes that a layer below holds wide open") {
  std::vector<float> v{1.0f};
  LayerPose layer(1);
  layer.set(0, 0.0f, 1.0f, BlendMode::kMinimum);
  blend_layer(v, layer, 1.0f);
  CHECK(v[0] == Approx(0.0f));
  v[0] = 0.3f;
  layer.set(0, 0.8f, 1.0f, BlendMode::kMinimum);  // an open blink value never opens a closed lid
  blend_layer(v, layer, 1.0f);
  CHECK(v[0] == Approx(0.3f));
}

TEST_CASE("clamping keeps every channel in range and turns NaN into neutral") {
  const Rig& rig = testing::nadine_rig();
  std::vector<float> v(rig.size(), 5.0f);
  v[0] = std::numeric_limits<float>::quiet_NaN();
  v[1] = -std::numeric_limits<float>::infinity();
  clamp_to_rig(v, rig);
  CHECK(v[0] == rig.channels[0].neutral);
  CHECK(v[1] == rig.channels[1].neutral);
  for (std::size_t i = 2; i < v.size(); ++i) CHECK(v[i] == rig.channels[i].max);
}

TEST_CASE("layer weights cross-fade with smoothstep and the stack evaluates bottom to top") {
  const Rig& rig = testing::nadine_rig();
  Timeline timeline(rig);
  const int jaw = testing::channel("jaw_open");
  timeline.layer(LayerId::kExpression).set(jaw, 0.4f, 1.0f, BlendMode::kOverride);
  timeline.layer(LayerId::kLipSync).set(jaw, 0.8f, 1.0f, BlendMode::kOverride);
  timeline.fade_layer(LayerId::kLipSync, 0.0, nadine::millis(200), 0);
  std::vector<float> out;
  timeline.evaluate(0, out);
  CHECK(out[static_cast<std::size_t>(jaw)] == Approx(0.8f));
  timeline.evaluate(nadine::millis(100), out);  // smoothstep(0.5) = 0.5
  CHECK(out[static_cast<std::size_t>(jaw)] == Approx(0.6f));
  timeline.evaluate(nadine::millis(50), out);   // smoothstep(0.25) = 0.15625 of the way down
  CHECK(out[static_cast<std::size_t>(jaw)] == Approx(0.8f - 0.4f * 0.15625f));
  timeline.evaluate(nadine::millis(200), out);
  CHECK(out[static_cast<std::size_t>(jaw)] == Approx(0.4f));
  CHECK(smoothstep(0.5) == Approx(0.5));
  CHECK(smoothstep(-1.0) == 0.0);
  CHECK(smoothstep(2.0) == 1.0);
}

TEST_CASE("the critically damped follower converges without overshoot at any tick period") {
  for (double dt : {0.01, 0.02, 0.2}) {
    CriticallyDamped f(0.0);
    double max_seen = 0.0;
    for (int i = 0; i < static_cast<int>(2.0 / dt); ++i) max_seen = std::max(max_seen, f.step(1.0, dt, 0.05));
    CHECK(max_seen <= 1.0 + 1e-9);
    CHECK(f.value() == Approx(1.0).margin(1e-3));
  }
}
