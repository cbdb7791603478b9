#include <catch2/catch.hpp>

#include "nadine/animation/expression.h"
#include "test_support.h"

using namespace nadine::animation;
using namespace nadine::animation::testing;
using nadine::millis;

namespace {

// The frame values after the expression's onset, with everything else of the engine at rest.
std::vector<float> face_after(const std::string& emotion, float intensity, Pad mood = {}) {
  const Rig& rig = nadine_rig();
  Timeline timeline(rig);
  Expression expression(rig, ExpressionConfig{});
  expression.set_affect(AffectInput{emotion, intensity, mood}, 0);
  expression.update(millis(1000), timeline.layer(LayerId::kExpression));
  std::vector<float> out;
  timeline.evaluate(millis(1000), out);
  return out;
}

float delta(const std::vector<float>& values, const std::string& name) {
  const int i = channel(name);
  return values[static_cast<std::size_t>(i)] - nadine_rig().channels[static_cast<std::size_t>(i)].neutral;
}

}  // namespace

TEST_CASE("each emotion moves the channels the spec names") {
  SECTION("happiness: lip corners up, cheeks up above intensity 0.5") {
    const auto v = face_after("happiness", 0.8f);
    CHECK(delta(v, "lip_corner_left") > 0.3f);
    CHECK(delta(v, "lip_corner_right") > 0.3f);
    CHECK(delta(v, "cheek_raise") > 0.3f);
    const auto weak = face_after("happiness", 0.3f);
    CHECK(delta(weak, "lip_corner_left") > 0.1f);  // I^0.7 keeps weak emotions visible
    CHECK(delta(weak, "cheek_raise") == Approx(0.0f));  // AU6 gated
  }
  SECTION("sadness: inner brows up, lip corners down, lids lowered") {
    const auto v = face_after("sadness", 0.8f);
    CHECK(delta(v, "brow_inner") > 0.2f);
    CHECK(delta(v, "lip_corner_left") < -0.3f);
    CHECK(delta(v, "lid_left") < -0.05f);
  }
  SECTION("surprise: brows up, lids wide, jaw drop") {
    const auto v = face_after("surprise", 0.8f);
    CHECK(delta(v, "brow_left") > 0.4f);
    CHECK(delta(v, "brow_inner") > 0.4f);
    CHECK(delta(v, "lid_left") > 0.15f);
    CHECK(delta(v, "jaw_open") > 0.2f);
  }
  SECTION("fear: brows up, lids wide, lips stretched, jaw slightly open") {
    const auto v = face_after("fear", 0.8f);
    CHECK(delta(v, "brow_left") > 0.2f);
    CHECK(delta(v, "lid_left") > 0.05f);
    CHECK(delta(v, "lip_stretch") > 0.3f);
    CHECK(delta(v, "jaw_open") > 0.05f);
  }
  SECTION("anger: brows down and together, lids tightened, lips pressed") {
    const auto v = face_after("anger", 0.8f);
    CHECK(delta(v, "brow_inner") < -0.3f);
    CHECK(delta(v, "brow_left") < -0.2f);
    CHECK(delta(v, "lid_left") < -0.1f);
    CHECK(delta(v, "lip_stretch") < -0.3f);
  }
  SECTION("disgust: nose wrinkled (upper lip), corners down, lower lip down") {
    const auto v = face_after("disgust", 0.8f);
    CHECK(delta(v, "nose_wrinkle") > 0.4f);
    CHECK(delta(v, "lip_corner_left") < -0.3f);
    CHECK(delta(v, "jaw_open") > 0.03f);
  }
  SECTION("neutral: the face rests") {
    const auto v = face_after("neutral", 1.0f);
    for (std::size_t i = 0; i < v.size(); ++i) CHECK(v[i] == Approx(nadine_rig().channels[i].neutral));
  }
}

TEST_CASE("mood sets a tonic baseline that the emotion overrides on its channels") {
  const auto content = face_after("neutral", 0.0f, Pad{0.8f, 0.5f, 0.0f});
  CHECK(delta(content, "lip_corner_left") == Approx(0.12f));
  CHECK(delta(content, "lid_left") == Approx(0.05f));
  const auto sad_in_good_mood = face_after("sadness", 0.8f, Pad{0.8f, 0.0f, 0.0f});
  CHECK(delta(sad_in_good_mood, "lip_corner_left") < -0.3f);
}

TEST_CASE("the expression rises over the onset, relaxes after hold_max and releases on neutral") {
  const Rig& rig = nadine_rig();
  ExpressionConfig config;
  Expression expression(rig, config);
  const auto corner = static_cast<std::size_t>(channel("lip_corner_left"));
  auto value_at = [&](nadine::Nanos t) {
    LayerPose pose(rig.size());
    expression.update(t, pose);
    return pose.value[corner];
  };
  expression.set_affect(AffectInput{"happiness", 1.0f, {}}, 0);
  const float full = expression.emotion_deltas("happiness", 1.0f)[corner];
  CHECK(value_at(millis(150)) == Approx(full * 0.5f).margin(0.01));  // half way through a 300 ms onset
  CHECK(value_at(millis(1000)) == Approx(full));
  // The same state again (affect publishes at 1 Hz) does not restart anything.
  expression.set_affect(AffectInput{"happiness", 1.0f, {}}, millis(2000));
  CHECK(value_at(millis(2100)) == Approx(full));
  // Held past hold_max_ms, it relaxes to the sustain level.
  CHECK(value_at(millis(4100)) > full * 0.9f);
  CHECK(value_at(millis(5500)) == Approx(full * 0.4f).margin(0.01));
  // Neutral releases over the offset.
  expression.set_affect(AffectInput{"neutral", 0.0f, {}}, millis(6000));
  CHECK(value_at(millis(7000)) == Approx(0.0f));
}

TEST_CASE("unknown labels and broken intensities read as neutral") {
  const auto v = face_after("ennui", 0.9f);
  for (std::size_t i = 0; i < v.size(); ++i) CHECK(v[i] == Approx(nadine_rig().channels[i].neutral));
  const auto nan = face_after("anger", std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < nan.size(); ++i) CHECK(std::isfinite(nan[i]));
}
