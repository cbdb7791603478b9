#include <catch2/catch.hpp>

#include <cmath>

#include "nadine/animation/idle.h"
#include "test_support.h"

using namespace nadine::animation;
using namespace nadine::animation::testing;
using nadine::millis;
using nadine::Nanos;

namespace {

// Counts closed-lid episodes in the frames of a simulated span.
struct BlinkCount {
  int blinks = 0;
  double min_lid = 1.0;
};

BlinkCount count_blinks(Idle& idle, const Rig& rig, double seconds, int hz = 50) {
  Timeline timeline(rig);
  const auto lid = static_cast<std::size_t>(channel("lid_left"));
  const Nanos period = nadine::kNanosPerSecond / hz;
  BlinkCount c;
  bool closed = false;
  for (Nanos t = 0; t < seconds_to_nanos(seconds); t += period) {
    timeline.layer(LayerId::kIdle).clear();
    timeline.layer(LayerId::kBlink).clear();
    idle.update(t, 1.0 / hz, timeline.layer(LayerId::kIdle), timeline.layer(LayerId::kBlink));
    std::vector<float> out;
    timeline.evaluate(t, out);
    const bool now_closed = out[lid] < 0.2f;
    if (now_closed && !closed) ++c.blinks;
    closed = now_closed;
    c.min_lid = std::min(c.min_lid, static_cast<double>(out[lid]));
  }
  return c;
}

}  // namespace

TEST_CASE("blink rate over a simulated minute stays within the configured range") {
  const Rig& rig = nadine_rig();
  const IdleConfig config;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    INFO("seed " << seed);
    Idle talking(rig, config, seed);
    talking.set_context(BlinkContext::kConversation);
    const auto c = count_blinks(talking, rig, 60.0);
    // Every scheduled blink is visible as a closed lid in the frames.
    CHECK(std::abs(c.blinks - static_cast<int>(talking.blink_count())) <= 1);  // one may be mid-way at the end
    CHECK(c.blinks >= 0.7 * config.blink_rate_conversation_per_min);
    CHECK(c.blinks <= 1.3 * config.blink_rate_conversation_per_min);
    Idle resting(rig, config, seed);
    resting.set_context(BlinkContext::kRest);
    const auto r = count_blinks(resting, rig, 60.0);
    CHECK(r.blinks >= 0.6 * config.blink_rate_rest_per_min);
    CHECK(r.blinks <= 1.4 * config.blink_rate_rest_per_min);
  }
}

TEST_CASE("a blink closes the lids even over a wide-eyed expression and opens slower than it closes") {
  const Rig& rig = nadine_rig();
  IdleConfig config;
  Idle idle(rig, config, 1);
  Timeline timeline(rig);
  const int lid = channel("lid_left");
  timeline.layer(LayerId::kExpression).set(lid, 1.0f, 1.0f, BlendMode::kOverride);  // surprise: wide open
  idle.update(0, 0.0, timeline.layer(LayerId::kIdle), timeline.layer(LayerId::kBlink));
  idle.request_blink(0);
  std::vector<double> lid_at_ms;
  for (int ms = 0; ms <= 250; ms += 5) {
    idle.update(millis(ms), 0.005, timeline.layer(LayerId::kIdle), timeline.layer(LayerId::kBlink));
    std::vector<float> out;
    timeline.evaluate(millis(ms), out);
    lid_at_ms.push_back(out[static_cast<std::size_t>(lid)]);
  }
  const double closed = *std::min_element(lid_at_ms.begin(), lid_at_ms.end());
  CHECK(closed == Approx(0.0).margin(1e-6));
  // Time from open to closed vs closed to open, at the half-way level.
  int first_half = -1, closed_at = -1, reopened = -1;
  for (std::size_t i = 0; i < lid_at_ms.size(); ++i) {
    if (first_half < 0 && lid_at_ms[i] < 0.5) first_half = static_cast<int>(i);
    if (closed_at < 0 && lid_at_ms[i] < 1e-6) closed_at = static_cast<int>(i);
    if (closed_at >= 0 && reopened < 0 && lid_at_ms[i] > 0.99) reopened = static_cast<int>(i);
  }
  REQUIRE(closed_at > 0);
  REQUIRE(reopened > 0);
  CHECK(closed_at * 5 <= config.blink_close_ms + 5);
  CHECK((reopened - closed_at) * 5 > config.blink_close_ms + config.blink_hold_ms);
}

TEST_CASE("breathing is faster and larger when aroused") {
  const Rig& rig = nadine_rig();
  auto breaths = [&](float arousal) {
    Idle idle(rig, IdleConfig{}, 3);
    idle.set_arousal(arousal);
    const auto torso = static_cast<std::size_t>(channel("torso_lean"));
    LayerPose pose(rig.size()), blink(rig.size());
    int crossings = 0;
    float previous = 0.0f, peak = 0.0f;
    for (int i = 0; i < 3000; ++i) {
      idle.update(millis(20) * i, 0.02, pose, blink);
      const float v = pose.value[torso];
      if (previous < 0.0f && v >= 0.0f) ++crossings;
      previous = v;
      peak = std::max(peak, v);
    }
    return std::pair{crossings, peak};
  };
  const auto calm = breaths(-1.0f);
  const auto neutral = breaths(0.0f);
  const auto aroused = breaths(1.0f);
  CHECK(neutral.first == Approx(15).margin(1));  // 15 breaths per minute
  CHECK(calm.first < neutral.first);
  CHECK(aroused.first > neutral.first);
  CHECK(aroused.second > calm.second);
}
