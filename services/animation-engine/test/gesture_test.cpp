#include <catch2/catch.hpp>

#include <cmath>

#include "nadine/animation/gesture.h"
#include "test_support.h"

using namespace nadine::animation;
using namespace nadine::animation::testing;
using nadine::millis;

namespace {

const GestureLibrary& library() {
  static const GestureLibrary lib = GestureLibrary::load_dir(source_path("configs/gestures"), nadine_rig());
  return lib;
}

GestureLibrary parse(const std::string& yaml) {
  GestureLibrary lib;
  lib.read(nadine::ConfigNode::parse(yaml, "<test>"), nadine_rig());
  return lib;
}

const char* kTwoClips = R"(
clips:
  - name: long_tilt
    categories: [question]
    blend_in_ms: 0
    blend_out_ms: 0
    channels:
      head_pitch: [[0, 0.3], [3000, 0.3]]
  - name: short_nod
    categories: [agreement]
    blend_in_ms: 0
    blend_out_ms: 0
    channels:
      head_pitch: [[0, -0.2], [500, -0.2]]
)";

}  // namespace

TEST_CASE("the clip library covers every interaction category of the spec") {
  for (const char* category : {"greeting", "farewell", "compliment", "thanks", "agreement", "disagreement", "question",
                               "explaining", "reference", "thinking", "insult", "apology", "small talk"}) {
    INFO(category);
    CHECK_FALSE(library().by_category(category).empty());
  }
  for (const auto& clip : library().clips()) {
    INFO(clip.name);
    CHECK(clip.duration_ms > 0);
    CHECK(clip.stroke_ms <= clip.duration_ms);
  }
}

TEST_CASE("keyframes ease with smoothstep between keys and hold outside") {
  ClipTrack track;
  track.keys = {{0, 0.0f}, {100, 1.0f}};
  CHECK(track.sample(-5) == 0.0f);
  CHECK(track.sample(50) == Approx(0.5f));
  CHECK(track.sample(25) == Approx(0.15625f));
  CHECK(track.sample(500) == 1.0f);
}

TEST_CASE("a newer clip overrides an older one, which resumes when the newer ends") {
  const auto lib = parse(kTwoClips);
  const Rig& rig = nadine_rig();
  GesturePlayer player(rig, lib, GestureConfig{0.0, 0.0, 0.7, 200.0}, 7);
  const auto pitch = static_cast<std::size_t>(channel("head_pitch"));
  player.play(*lib.by_name("long_tilt"), 0, 1.0, 0.5f, 0.0f);
  player.play(*lib.by_name("short_nod"), millis(1000), 1.0, 0.5f, 0.0f);
  auto at = [&](nadine::Nanos t) {
    LayerPose pose(rig.size());
    player.update(t, pose);
    return std::pair{pose.value[pitch], pose.weight[pitch]};
  };
  CHECK(at(millis(500)).first == Approx(0.3f));
  CHECK(at(millis(1200)).first == Approx(-0.2f));
  CHECK(at(millis(1600)).first == Approx(0.3f));  // resumed
  CHECK(at(millis(2900)).second == Approx(1.0f));
  CHECK(at(millis(3100)).second == Approx(0.0f));  // bounded lifetime
  CHECK(player.active_count() == 0);
}

TEST_CASE("a clip blends in from the current output instead of jumping to its first key") {
  const Rig& rig = nadine_rig();
  GesturePlayer player(rig, library(), GestureConfig{}, 3);
  const auto* clip = library().by_name("insult_withdraw");
  REQUIRE(clip);
  player.play(*clip, 0, 1.0, 0.5f, 0.0f);
  Timeline timeline(rig);
  const auto torso = static_cast<std::size_t>(channel("torso_lean"));
  // Something else holds the torso forward below the gesture layer.
  timeline.layer(LayerId::kIdle).set(static_cast<int>(torso), 0.2f, 1.0f, BlendMode::kAdditive);
  float previous = 0.2f;
  for (int ms = 0; ms <= 600; ms += 20) {
    timeline.layer(LayerId::kGesture).clear();
    player.update(millis(ms), timeline.layer(LayerId::kGesture));
    std::vector<float> out;
    timeline.evaluate(millis(ms), out);
    CHECK(std::abs(out[torso] - previous) < 0.06f);
    previous = out[torso];
  }
  CHECK(previous < -0.2f);  // it did arrive at the withdrawn pose
}

TEST_CASE("the same clip is not chosen again within its minimum gap") {
  const auto lib = parse(kTwoClips);
  GesturePlayer player(nadine_rig(), lib, GestureConfig{}, 11);
  const auto* first = player.choose("question", "", 0);
  REQUIRE(first);
  player.play(*first, 0, 1.0, 0.5f, 0.0f);
  CHECK(player.choose("question", "", millis(1000)) == nullptr);  // default min_gap 4 s
  CHECK(player.choose("question", "", millis(4000)) == first);
  CHECK(player.choose("unknown_category", "", 0) == nullptr);
  CHECK(player.choose("", "short_nod", 0) == lib.by_name("short_nod"));  // an explicit name wins
}

TEST_CASE("the stroke lands on a reachable word onset, compressing preparation to 0.7 at most") {
  auto a = align_stroke(400, {0, 150, 320, 900});
  CHECK(a.delay_ms == 0.0);
  CHECK(a.prep_scale == Approx(0.8));  // 320 ms / 400 ms
  auto b = align_stroke(400, {0, 150, 600});
  CHECK(b.delay_ms == Approx(200.0));
  CHECK(b.prep_scale == 1.0);
  auto c = align_stroke(400, {0, 100});  // no word reachable: start at once
  CHECK(c.delay_ms == 0.0);
  CHECK(c.prep_scale == 1.0);
}

TEST_CASE("gesture files with errors are rejected with the key that is wrong") {
  CHECK_THROWS_WITH(parse("clips:\n  - name: x\n    channels:\n      elbow: [[0, 0]]\n"),
                    Catch::Contains("elbow") && Catch::Contains("not a channel"));
  CHECK_THROWS_WITH(parse("clips:\n  - name: x\n    channels:\n      head_yaw: [[0, 0], [0, 1]]\n"),
                    Catch::Contains("increase"));
  CHECK_THROWS_WITH(parse("clips:\n  - name: x\n    channels:\n      jaw_open: [[0, -0.5]]\n"),
                    Catch::Contains("outside the channel range"));
  CHECK_THROWS_WITH(parse("clips:\n  - name: x\n    channels:\n      head_yaw: [1, 2]\n"), Catch::Contains("[ms, value]"));
  CHECK_THROWS_WITH(parse("clips:\n  - name: x\n    colour: red\n    channels:\n      head_yaw: [[0, 0], [10, 1]]\n"),
                    Catch::Contains("unknown key"));
  CHECK_THROWS_WITH(parse("clips:\n  - name: x\n    channels: {}\n"), Catch::Contains("at least one channel"));
}
