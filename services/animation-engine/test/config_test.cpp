#include <catch2/catch.hpp>

#include "nadine/animation/animation_config.h"
#include "test_support.h"

using namespace nadine::animation;
using namespace nadine::animation::testing;
using nadine::ConfigError;
using nadine::ConfigNode;

namespace {

AnimationConfig parse(const std::string& yaml) {
  auto root = ConfigNode::parse(yaml, "<test>");
  auto config = read_animation_config(root.child("animation"));
  root.finish();
  return config;
}

Rig parse_rig(const std::string& yaml) {
  auto root = ConfigNode::parse(yaml, "<rig>");
  return read_rig(root.child("rig"));
}

}  // namespace

TEST_CASE("the shipped config.yaml holds every default and reads back equal to the struct defaults") {
  auto root = ConfigNode::load_file(source_path("services/animation-engine/config.yaml"), false);
  const auto read = read_animation_config(root.child("animation"));
  root.finish();
  const AnimationConfig defaults;
  CHECK(read.tick_hz == defaults.tick_hz);
  CHECK(read.seed == defaults.seed);
  CHECK(read.speech.prosody.voice == defaults.speech.prosody.voice);
  CHECK(read.speech.prosody.rate_wpm == defaults.speech.prosody.rate_wpm);
  CHECK(read.speech.prebuffer_ms == defaults.speech.prebuffer_ms);
  CHECK(read.lip_sync.min_closure_ms == defaults.lip_sync.min_closure_ms);
  CHECK(read.expression.hold_max_ms == defaults.expression.hold_max_ms);
  CHECK(read.gaze.head_share == defaults.gaze.head_share);
  CHECK(read.gaze.listen_look_mean_s == defaults.gaze.listen_look_mean_s);
  CHECK(read.idle.blink_rate_conversation_per_min == defaults.idle.blink_rate_conversation_per_min);
  CHECK(read.idle.blink_open_ms == defaults.idle.blink_open_ms);
}

TEST_CASE("the Nadine rig loads with the published channel list") {
  const Rig& rig = nadine_rig();
  const std::vector<std::string> expected = {
      "head_yaw",  "head_pitch", "head_roll",       "eye_yaw",         "eye_pitch",  "lid_left",    "lid_right",
      "brow_left", "brow_right", "brow_inner",      "jaw_open",        "lip_corner_left", "lip_corner_right",
      "lip_pucker", "lip_stretch", "cheek_raise",   "nose_wrinkle",    "torso_lean", "arm_left_raise",
      "arm_right_raise", "hand_wave"};
  CHECK(rig.channel_names() == expected);
  for (const auto& c : rig.channels) {
    CHECK(c.min < c.max);
    CHECK(c.neutral >= c.min);
    CHECK(c.neutral <= c.max);
  }
  for (const char* emotion : {"happiness", "sadness", "surprise", "fear", "anger", "disgust", "neutral"}) {
    CHECK(rig.emotions.count(emotion) == 1);
  }
  for (int v = 0; v < kVisemeCount; ++v) CHECK_FALSE(rig.viseme_poses[static_cast<std::size_t>(v)].empty());
}

TEST_CASE("animation config errors name the key") {
  CHECK_THROWS_WITH(parse("animation:\n  tick_hz: 5\n"), Catch::Contains("animation.tick_hz") && Catch::Contains("out of range"));
  CHECK_THROWS_WITH(parse("animation:\n  tick_rate: 50\n"), Catch::Contains("tick_rate") && Catch::Contains("unknown key"));
  CHECK_THROWS_WITH(parse("animation:\n  speech:\n    rate_wpm: 2000\n"), Catch::Contains("animation.speech.rate_wpm"));
  CHECK_THROWS_WITH(parse("animation:\n  speech:\n    voice: ''\n"), Catch::Contains("voice"));
  CHECK_THROWS_WITH(parse("animation:\n  speech:\n    interrupt_fade_ms: 500\n"), Catch::Contains("interrupt_fade_ms"));
  CHECK_THROWS_WITH(parse("animation:\n  gaze:\n    listen_look_mean_s: 9\n"), Catch::Contains("min ≤ mean ≤ max"));
  CHECK_THROWS_WITH(parse("animation:\n  idle:\n    blink_close_ms: 300\n    blink_open_ms: 300\n"),
                    Catch::Contains("100–400 ms"));
  CHECK_THROWS_WITH(parse("animation:\n  lip_sync:\n    jaw_time_constant_ms: fast\n"), Catch::Contains("not a valid value"));
  CHECK_THROWS_WITH(parse("animation:\n  seed: -3\n"), Catch::Contains("seed"));
  CHECK(parse("animation:\n  tick_hz: 100\n  seed: 42\n").tick_hz == 100);
}

TEST_CASE("rig errors name the channel and the key") {
  const std::string ok_channel = "    - {name: jaw_open, min: 0, max: 1, neutral: 0}\n";
  CHECK_THROWS_WITH(parse_rig("rig:\n  name: x\n"), Catch::Contains("channels") && Catch::Contains("required"));
  CHECK_THROWS_WITH(parse_rig("rig:\n  channels:\n    - {name: a, min: 1, max: 0}\n"), Catch::Contains("greater than min"));
  CHECK_THROWS_WITH(parse_rig("rig:\n  channels:\n" + ok_channel + ok_channel), Catch::Contains("listed twice"));
  CHECK_THROWS_WITH(parse_rig("rig:\n  channels:\n    - {name: a, min: 0, max: 1, neutral: 2}\n"), Catch::Contains("neutral"));
  CHECK_THROWS_WITH(parse_rig("rig:\n  channels:\n    - {name: a, min: 0, max: 3}\n"), Catch::Contains("max"));
  CHECK_THROWS_WITH(parse_rig("rig:\n  channels:\n" + ok_channel + "  action_units:\n    AU1: {brow: 1}\n"),
                    Catch::Contains("brow") && Catch::Contains("not a channel"));
  CHECK_THROWS_WITH(parse_rig("rig:\n  channels:\n" + ok_channel + "  emotions:\n    joy: [{au: AU99}]\n"),
                    Catch::Contains("AU99"));
  CHECK_THROWS_WITH(parse_rig("rig:\n  channels:\n" + ok_channel + "  visemes:\n    XX: {jaw_open: 1}\n"),
                    Catch::Contains("not a viseme"));
  CHECK_THROWS_WITH(parse_rig("rig:\n  channels:\n" + ok_channel + "  colour: red\n"), Catch::Contains("unknown key"));
}

TEST_CASE("a missing rig file or gesture folder is a clear error from the engine factory") {
  AnimationConfig config;
  config.rig_file = "configs/robots/no_such_robot.yaml";
  auto engine = AnimationEngine::create_from_files(config, NADINE_SOURCE_DIR);
  REQUIRE_FALSE(engine);
  CHECK_THAT(engine.error().message, Catch::Contains("no_such_robot.yaml"));
  config = AnimationConfig{};
  config.gestures_dir = "configs/no_gestures_here";
  auto engine2 = AnimationEngine::create_from_files(config, NADINE_SOURCE_DIR);
  REQUIRE_FALSE(engine2);
  CHECK_THAT(engine2.error().message, Catch::Contains("no_gestures_here"));
}
