// Saving and reloading the engine state (spec §10).
#include "nadine/affect/engine_state_io.h"

#include <filesystem>
#include <fstream>

#include "affect_test_util.h"
#include "nadine/affect/affect_service.h"
#include "nadine/common/clock.h"

using namespace nadine::affect;

namespace {

AffectEngine engine_mid_conversation() {
  AffectEngine engine(ModelSettings{}, nadine::affect::test::example_host());
  (void)engine.on_emotion(1000, EmotionLabel::kAnger, 0.8, "u1");
  (void)engine.on_emotion(2300, EmotionLabel::kHappiness, 0.35, "u-2");
  (void)engine.on_emotion(2900, EmotionLabel::kAnger, 0.6, "u1");
  engine.advance_to(4100);
  return engine;
}

}  // namespace

TEST_CASE("A state survives JSON and the reloaded engine continues bit-identically") {
  AffectEngine original = engine_mid_conversation();
  const std::string hash = settings_hash(original.settings());
  const std::string text = serialize_state(original.save_state(), hash);
  const auto parsed = parse_state(text, hash);
  REQUIRE(parsed);
  CHECK(*parsed == original.save_state());

  AffectEngine reloaded(ModelSettings{}, Personality{});
  REQUIRE(reloaded.restore_state(*parsed));
  (void)original.on_emotion(6000, EmotionLabel::kFear, 0.7, "u1");
  (void)reloaded.on_emotion(6000, EmotionLabel::kFear, 0.7, "u1");
  original.advance_to(40000);
  reloaded.advance_to(40000);
  CHECK(reloaded.save_state() == original.save_state());
  CHECK(reloaded.snapshot() == original.snapshot());
}

TEST_CASE("A state of other model settings or malformed text is rejected") {
  const AffectEngine engine = engine_mid_conversation();
  const std::string text = serialize_state(engine.save_state(), "0123456789abcdef");
  const auto other = parse_state(text, "fedcba9876543210");
  REQUIRE_FALSE(other);
  CHECK(other.error().code == nadine::ErrorCode::kRejected);
  CHECK_FALSE(parse_state("{", "x"));
  CHECK_FALSE(parse_state("{\"format\":\"something else\"}", "x"));
  std::string broken = text;
  broken.replace(broken.find("\"anger\""), 7, "\"rage\"");
  const auto bad_label = parse_state(broken, "0123456789abcdef");
  REQUIRE_FALSE(bad_label);
  CHECK(bad_label.error().message.find("rage") != std::string::npos);
}

TEST_CASE("State files are written atomically and read back") {
  const std::filesystem::path file = NADINE_BINARY_DIR "/affect_state_io_test.json";
  std::filesystem::remove(file);
  CHECK(load_state_file(file, "x").error().code == nadine::ErrorCode::kNotFound);
  const AffectEngine engine = engine_mid_conversation();
  REQUIRE(save_state_file(file, engine.save_state(), "h"));
  CHECK_FALSE(std::filesystem::exists(file.string() + ".tmp"));
  const auto loaded = load_state_file(file, "h");
  REQUIRE(loaded);
  CHECK(*loaded == engine.save_state());
  CHECK_FALSE(save_state_file("/nonexistent-dir/state.json", engine.save_state(), "h"));
}

TEST_CASE("The service resumes a saved state at its engine time and rejects another personality") {
  AffectConfig config;
  config.personality = nadine::affect::test::example_host();
  const AffectEngine engine = engine_mid_conversation();
  nadine::ManualClock clock(nadine::millis(77'000'000));
  AffectService service(config, clock);
  REQUIRE(service.restore(engine.save_state()));
  const auto state = service.poll();
  REQUIRE(state);
  CHECK(state->t_ms == 4100);
  CHECK(state->mood == engine.mood());
  clock.advance_ms(400);  // the next tick was due at 4500
  REQUIRE(service.poll());
  CHECK(service.engine().ticks_run() == 1);

  AffectConfig other = config;
  other.personality.n = -0.6;
  AffectService stranger(other, clock);
  CHECK_FALSE(stranger.restore(engine.save_state()));
}
