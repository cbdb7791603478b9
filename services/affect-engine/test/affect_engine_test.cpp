// AffectEngine in time: ticks, events, decay, the properties of specs/affect-model.md §15.
#include "nadine/affect/affect_engine.h"

#include <cmath>
#include <random>
#include <vector>

#include "affect_test_util.h"
#include "nadine/affect/affect_model.h"

using namespace nadine::affect;
using nadine::affect::test::check_pad;
using nadine::affect::test::example_host;
using nadine::affect::test::in_cube;

namespace {

struct TimedEvent {
  std::int64_t t_ms;
  EmotionLabel label;
  double intensity;
};

// A seeded random conversation: non-neutral labels, intensities in [0, 1], gaps of 0.2–8 s.
std::vector<TimedEvent> random_events(unsigned seed, int count) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> label(0, kEmotionCount - 1), gap(200, 8000);
  std::uniform_real_distribution<double> intensity(0.0, 1.0);
  std::vector<TimedEvent> out;
  std::int64_t t = 0;
  for (int i = 0; i < count; ++i) {
    t += gap(rng);
    out.push_back({t, label_at(label(rng)), intensity(rng)});
  }
  return out;
}

// Everything of a snapshot except the last appraisal (which neutral events do change).
bool same_trajectory_point(const AffectSnapshot& a, const AffectSnapshot& b) {
  return a.t_ms == b.t_ms && a.emotion == b.emotion && a.emotion_intensity == b.emotion_intensity &&
         a.emotion_pad == b.emotion_pad && a.emotion_weight == b.emotion_weight && a.active == b.active &&
         a.mood == b.mood && a.phase == b.phase && a.default_mood == b.default_mood;
}

}  // namespace

TEST_CASE("A new engine starts at the default mood with no emotion") {
  AffectEngine engine(ModelSettings{}, example_host());
  const AffectSnapshot s = engine.snapshot();
  CHECK(s.t_ms == 0);
  check_pad(s.mood, {0.164, 0.507, 0.152});
  CHECK(s.mood == s.default_mood);
  CHECK(s.emotion == EmotionLabel::kNeutral);
  CHECK(s.emotion_intensity == 0.0);
  CHECK(s.emotion_pad == Pad{0, 0, 0});
  CHECK(s.phase == MoodPhase::kAtDefault);
  CHECK(s.mood_display == "moderate Exuberant");
  CHECK(engine.next_tick_ms() == 500);
}

TEST_CASE("Example 2: anger 0.8 at t = 0, then one tick") {
  AffectEngine engine(ModelSettings{}, example_host());
  const auto stored = engine.on_emotion(0, EmotionLabel::kAnger, 0.8, "u1");
  REQUIRE(stored);
  CHECK(*stored == Approx(0.867582).margin(1e-6));
  REQUIRE(engine.entries().size() == 1);
  CHECK(engine.entries()[0].baseline == Approx(0.04).margin(1e-12));
  CHECK(engine.entries()[0].x_end == 33);
  CHECK(engine.entries()[0].cause == "u1");

  CHECK(engine.advance_to(500) == 1);
  check_pad(engine.mood(), {0.153901, 0.508244, 0.153468});
  CHECK(display_label(engine.mood()) == "moderate Exuberant");
  CHECK(engine.label_intensity(EmotionLabel::kAnger) == Approx(0.842582).margin(1e-6));
  const AffectSnapshot s = engine.snapshot();
  CHECK(s.emotion == EmotionLabel::kAnger);
  CHECK(s.emotion_cause == "u1");
  CHECK(s.emotion_baseline == Approx(0.04).margin(1e-12));
  check_pad(s.emotion_pad, {-0.51, 0.59, 0.25}, 1e-12);
  CHECK(s.phase == MoodPhase::kEmotion);
}

TEST_CASE("Example 2 with pull_mode alma_literal lowers arousal and dominance under anger") {
  ModelSettings settings;
  settings.pull_mode = PullMode::kAlmaLiteral;
  AffectEngine engine(settings, example_host());
  REQUIRE(engine.on_emotion(0, EmotionLabel::kAnger, 0.8, "u1"));
  engine.advance_to(500);
  check_pad(engine.mood(), {0.155324, 0.503495, 0.151736});
}

TEST_CASE("Ticks fall at multiples of tick_ms and an event at a tick time runs after that tick") {
  AffectEngine engine(ModelSettings{}, Personality{});
  CHECK(engine.advance_to(499) == 0);
  CHECK(engine.advance_to(1000) == 2);
  CHECK(engine.now_ms() == 1000);
  CHECK(engine.next_tick_ms() == 1500);
  REQUIRE(engine.on_emotion(1500, EmotionLabel::kHappiness, 0.5, ""));
  CHECK(engine.ticks_run() == 3);
  CHECK(engine.entries().at(0).calls == 0);
}

TEST_CASE("Late timestamps are applied now") {
  AffectEngine engine(ModelSettings{}, Personality{});
  engine.advance_to(5000);
  REQUIRE(engine.on_emotion(1000, EmotionLabel::kFear, 0.7, ""));
  CHECK(engine.now_ms() == 5000);
  CHECK(engine.snapshot().last_appraisal.t_ms == 5000);
}

TEST_CASE("Bad appraisals are rejected with a clear error and change nothing") {
  AffectEngine engine(ModelSettings{}, Personality{});
  const auto nan = engine.on_emotion(0, EmotionLabel::kAnger, std::nan(""), "");
  REQUIRE_FALSE(nan);
  CHECK(nan.error().message.find("NaN") != std::string::npos);
  const auto unknown = engine.on_emotion(0, "joy", 0.5, "");
  REQUIRE_FALSE(unknown);
  CHECK(unknown.error().message.find("'joy'") != std::string::npos);
  CHECK(engine.entries().empty());
  CHECK_FALSE(engine.snapshot().last_appraisal.present);
}

TEST_CASE("Intensities outside [0, 1] are clamped") {
  AffectEngine engine(ModelSettings{}, Personality{});
  ModelSettings none;
  none.modulation = ModulationMode::kNone;
  AffectEngine plain(none, Personality{});
  CHECK(*plain.on_emotion(0, EmotionLabel::kSadness, 3.0, "") == 1.0);
  CHECK(*plain.on_emotion(0, EmotionLabel::kSadness, -1.0, "") == 0.0);
}

TEST_CASE("Pitfall 3: an appraisal below the personality floor is stored at b_e and never moves the mood") {
  ModelSettings settings;
  settings.modulation = ModulationMode::kNone;
  const Personality grumpy{0, 0, 0, -1, 1};  // b(anger) = 0.4
  AffectEngine engine(settings, grumpy);
  const auto stored = engine.on_emotion(0, EmotionLabel::kAnger, 0.2, "");
  REQUIRE(stored);
  CHECK(*stored == Approx(0.4).margin(1e-12));
  const Pad before = engine.mood();
  engine.advance_to(2000);
  CHECK(engine.mood() == before);
  CHECK(engine.entries().empty());
}

TEST_CASE("Property 1: mood stays in the cube, intensities in [0, 1], active entries above baseline") {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    ModelSettings settings;
    settings.decay_fn = static_cast<DecayFn>(seed % 3);
    settings.modulation = static_cast<ModulationMode>(seed % 4);
    settings.pull_mode = static_cast<PullMode>(seed % 2);
    AffectEngine engine(settings, seed % 2 ? example_host() : Personality{1, 1, 1, -1, 1});
    for (const TimedEvent& e : random_events(seed, 300)) {
      const auto stored = engine.on_emotion(e.t_ms, e.label, e.intensity, "");
      REQUIRE(stored);
      CHECK(*stored >= 0.0);
      CHECK(*stored <= 1.0);
      CHECK(in_cube(engine.mood()));
      for (const EmotionEntry& entry : engine.entries()) {
        CHECK(entry.intensity >= 0.0);
        CHECK(entry.intensity <= 1.0);
        CHECK(entry.intensity >= entry.baseline);
      }
      const AffectSnapshot s = engine.snapshot();
      for (const ActiveEmotion& active : s.active) {
        CHECK(active.intensity > personality_baseline(engine.personality(), active.label, settings));
      }
      CHECK(in_cube(s.emotion_pad));
    }
  }
}

TEST_CASE("Property 2: with no events the mood follows the closed form and equals M0 after k* + 1 ticks") {
  const ModelSettings settings;
  const double c = settings.return_factor();
  // A default mood on a face of the cube, started from the opposite face: the worst case delta = 2.
  const Personality extreme{1, 1, 1, -1, 1};
  AffectEngine engine(settings, extreme);
  const Pad m0 = engine.default_mood();
  REQUIRE(m0[kD] == 1.0);
  EngineState state = engine.save_state();
  const Pad start{-0.9, 0.8, -1.0};
  state.mood = start;
  REQUIRE(engine.restore_state(state));
  double delta = 0.0;
  for (int i = 0; i < 3; ++i) delta = std::max(delta, std::fabs(m0[i] - start[i]));
  REQUIRE(delta == 2.0);
  const int k_star = static_cast<int>(std::ceil(std::log(settings.snap_default / delta) / std::log(1.0 - c)));
  CHECK(k_star + 1 == 773);  // the spec's figure for delta = 2 with defaults

  Pad previous = start;
  for (int k = 1; k <= k_star; ++k) {
    engine.run_next_tick();
    const double factor = std::pow(1.0 - c, k);
    for (int i = 0; i < 3; ++i) {
      CHECK(engine.mood()[i] == Approx(m0[i] + factor * (start[i] - m0[i])).margin(1e-9));
      // Never away from M0 on any axis.
      CHECK(std::fabs(engine.mood()[i] - m0[i]) <= std::fabs(previous[i] - m0[i]));
    }
    CHECK(engine.snapshot().phase == MoodPhase::kReturning);
    REQUIRE(engine.mood() != m0);
    previous = engine.mood();
  }
  engine.run_next_tick();
  CHECK(engine.mood() == m0);
  CHECK(engine.snapshot().phase == MoodPhase::kAtDefault);
  // Within the return time T.
  CHECK(engine.now_ms() <= settings.mood_return_ms);
}

TEST_CASE("Property 2: after a burst of emotions the mood is back at the default within the return time") {
  const ModelSettings settings;
  AffectEngine engine(settings, example_host());
  std::int64_t last = 0;
  for (const TimedEvent& e : random_events(42, 30)) {
    REQUIRE(engine.on_emotion(e.t_ms, e.label, e.intensity, ""));
    last = e.t_ms;
  }
  REQUIRE(engine.mood() != engine.default_mood());
  // Emotions die within emotion_decay_ms, then the return takes at most 0.65 T.
  engine.advance_to(last + settings.emotion_decay_ms + settings.mood_return_ms);
  CHECK(engine.mood() == engine.default_mood());
}

TEST_CASE("Property 3: repeated anger makes the octant Hostile and keeps it there") {
  for (const Personality& personality :
       {Personality{}, example_host(), Personality{0.4, 0.3, 0.6, 0.5, -0.2}}) {
    AffectEngine engine(ModelSettings{}, personality);
    int hostile_from = -1;
    for (int i = 0; i < 120; ++i) {  // 0.9 every 4 s for 8 minutes
      const std::int64_t t = 4000 * i;
      REQUIRE(engine.on_emotion(t, EmotionLabel::kAnger, 0.9, "user-1"));
      for (int tick = 0; tick < 8; ++tick) {
        engine.run_next_tick();
        const bool hostile = octant_name(engine.mood()) == std::string_view("Hostile");
        if (hostile && hostile_from < 0) hostile_from = i;
        if (hostile_from >= 0) {
          INFO("event " << i << " tick " << tick);
          CHECK(hostile);
        }
      }
    }
    CHECK(hostile_from >= 0);
  }
}

TEST_CASE("Property 3: for a neutral personality the first tick after anger already reads Hostile") {
  AffectEngine engine(ModelSettings{}, Personality{});
  REQUIRE(engine.on_emotion(0, EmotionLabel::kAnger, 0.9, ""));
  engine.run_next_tick();
  CHECK(octant_name(engine.mood()) == std::string_view("Hostile"));
}

TEST_CASE("Property 4: a positive event in a hostile mood is damped") {
  const Personality host = example_host();
  // Drive the mood hostile with anger, let the anger die out, then compare one happiness event.
  AffectEngine angry(ModelSettings{}, host);
  for (int i = 0; i < 40; ++i) REQUIRE(angry.on_emotion(4000 * i, EmotionLabel::kAnger, 0.9, ""));
  angry.advance_to(4000 * 40 + 20000);
  REQUIRE(angry.entries().empty());
  REQUIRE(octant_name(angry.mood()) == std::string_view("Hostile"));
  AffectEngine calm(ModelSettings{}, host);
  calm.advance_to(angry.now_ms());
  const double in_hostile = *angry.on_emotion(angry.now_ms(), EmotionLabel::kHappiness, 0.7, "");
  const double at_rest = *calm.on_emotion(calm.now_ms(), EmotionLabel::kHappiness, 0.7, "");
  CHECK(in_hostile < at_rest);
  const double anger_hostile = *angry.on_emotion(angry.now_ms(), EmotionLabel::kAnger, 0.5, "");
  const double anger_rest = *calm.on_emotion(calm.now_ms(), EmotionLabel::kAnger, 0.5, "");
  CHECK(anger_hostile > anger_rest);
}

TEST_CASE("Property 5: neutral events leave the whole trajectory bit-identical") {
  const std::vector<TimedEvent> events = random_events(9, 80);
  AffectEngine plain(ModelSettings{}, example_host());
  AffectEngine with_neutral(ModelSettings{}, example_host());
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> raw(-0.5, 1.5);
  std::vector<AffectSnapshot> a, b;
  for (const TimedEvent& e : events) {
    // Neutral events before, at and after the real one.
    const double r = raw(rng);
    CHECK(*with_neutral.on_emotion(e.t_ms - 100, EmotionLabel::kNeutral, r, "") == clamp01(r));
    CHECK(*with_neutral.on_emotion(e.t_ms, "neutral", 0.9, "") == 0.9);
    REQUIRE(plain.on_emotion(e.t_ms, e.label, e.intensity, ""));
    REQUIRE(with_neutral.on_emotion(e.t_ms, e.label, e.intensity, ""));
    CHECK(*with_neutral.on_emotion(e.t_ms, EmotionLabel::kNeutral, 1.0, "") == 1.0);
    for (int i = 0; i < 3; ++i) {
      plain.run_next_tick();
      with_neutral.run_next_tick();
      a.push_back(plain.snapshot());
      b.push_back(with_neutral.snapshot());
    }
  }
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) CHECK(same_trajectory_point(a[i], b[i]));
  CHECK(plain.entries() == with_neutral.entries());
}

TEST_CASE("Property 6: batch replay and interleaved advance_to calls give bit-identical snapshots") {
  const std::vector<TimedEvent> events = random_events(21, 60);
  const std::int64_t end = events.back().t_ms + 30000;
  auto replay = [&](unsigned interleave_seed) {
    AffectEngine engine(ModelSettings{}, Personality{0.4, 0.3, 0.6, 0.5, -0.2});
    std::mt19937 rng(interleave_seed);
    std::uniform_int_distribution<int> jitter(0, 3000);
    for (const TimedEvent& e : events) {
      if (interleave_seed != 0) {
        // Arbitrary extra advance_to calls before the event, never past it.
        const std::int64_t t = std::max(engine.now_ms(), e.t_ms - jitter(rng));
        engine.advance_to(t);
        engine.advance_to(t);
      }
      REQUIRE(engine.on_emotion(e.t_ms, e.label, e.intensity, "x"));
    }
    engine.advance_to(end);
    return std::make_pair(engine.snapshot(), engine.save_state());
  };
  const auto batch = replay(0);
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto interleaved = replay(seed);
    CHECK(interleaved.first == batch.first);
    CHECK(interleaved.second == batch.second);
  }
}

TEST_CASE("Property 7: a label's value is the maximum over its entries, which decay independently") {
  ModelSettings settings;
  settings.modulation = ModulationMode::kNone;
  AffectEngine engine(settings, Personality{});
  REQUIRE(engine.on_emotion(0, EmotionLabel::kSadness, 0.3, "a"));
  engine.advance_to(2000);  // 4 calls: 0.3 - 4/40 = 0.2
  REQUIRE(engine.on_emotion(2000, EmotionLabel::kSadness, 0.6, "b"));
  REQUIRE(engine.entries().size() == 2);
  CHECK(engine.label_intensity(EmotionLabel::kSadness) == Approx(0.6));
  CHECK(engine.snapshot().emotion_cause == "b");
  engine.advance_to(2500);
  CHECK(engine.entries()[0].intensity == Approx(0.3 - 5.0 / 40));
  CHECK(engine.entries()[1].intensity == Approx(0.6 - 1.0 / 40));
  engine.advance_to(6000);  // the first entry is gone after its 12th call
  REQUIRE(engine.entries().size() == 1);
  CHECK(engine.entries()[0].cause == "b");
}

TEST_CASE("The dominant emotion is the strongest, ties going to happiness, sadness, anger, fear, disgust") {
  ModelSettings settings;
  settings.modulation = ModulationMode::kNone;
  AffectEngine engine(settings, Personality{});
  REQUIRE(engine.on_emotion(0, EmotionLabel::kAnger, 0.5, ""));
  REQUIRE(engine.on_emotion(0, EmotionLabel::kSadness, 0.5, ""));
  REQUIRE(engine.on_emotion(0, EmotionLabel::kFear, 0.4, ""));
  AffectSnapshot s = engine.snapshot();
  CHECK(s.emotion == EmotionLabel::kSadness);
  REQUIRE(s.active.size() == 3);
  CHECK(s.active[0].label == EmotionLabel::kAnger);  // alphabetical
  CHECK(s.emotion_weight == Approx(1.4));
  const Pad& anger = emotion_pad(EmotionLabel::kAnger, settings.pad_table);
  const Pad& fear = emotion_pad(EmotionLabel::kFear, settings.pad_table);
  const Pad& sad = emotion_pad(EmotionLabel::kSadness, settings.pad_table);
  for (int i = 0; i < 3; ++i) {
    CHECK(s.emotion_pad[i] == Approx((0.5 * anger[i] + 0.4 * fear[i] + 0.5 * sad[i]) / 1.4).margin(1e-12));
  }
  REQUIRE(engine.on_emotion(0, EmotionLabel::kHappiness, 0.5, ""));
  CHECK(engine.snapshot().emotion == EmotionLabel::kHappiness);
}

TEST_CASE("set_personality resets the mood to the new default and drops every emotion") {
  AffectEngine engine(ModelSettings{}, Personality{});
  REQUIRE(engine.on_emotion(0, EmotionLabel::kFear, 0.9, ""));
  engine.advance_to(3000);
  engine.set_personality(example_host());
  check_pad(engine.mood(), {0.164, 0.507, 0.152});
  CHECK(engine.default_mood() == engine.mood());
  CHECK(engine.entries().empty());
}

TEST_CASE("A saved state restores into a new engine and continues bit-identically") {
  const std::vector<TimedEvent> events = random_events(5, 40);
  AffectEngine straight(ModelSettings{}, example_host());
  AffectEngine first(ModelSettings{}, example_host());
  for (std::size_t i = 0; i < events.size(); ++i) {
    REQUIRE(straight.on_emotion(events[i].t_ms, events[i].label, events[i].intensity, "u"));
    if (i < events.size() / 2)
      REQUIRE(first.on_emotion(events[i].t_ms, events[i].label, events[i].intensity, "u"));
  }
  AffectEngine second(ModelSettings{}, Personality{});
  REQUIRE(second.restore_state(first.save_state()));
  for (std::size_t i = events.size() / 2; i < events.size(); ++i) {
    REQUIRE(second.on_emotion(events[i].t_ms, events[i].label, events[i].intensity, "u"));
  }
  straight.advance_to(events.back().t_ms + 10000);
  second.advance_to(events.back().t_ms + 10000);
  CHECK(second.save_state() == straight.save_state());
}

TEST_CASE("A malformed state is rejected") {
  AffectEngine engine(ModelSettings{}, Personality{});
  EngineState state = engine.save_state();
  state.mood = {1.5, 0, 0};
  CHECK_FALSE(engine.restore_state(state));
  state = engine.save_state();
  state.next_tick_ms = 750;
  CHECK_FALSE(engine.restore_state(state));
  state = engine.save_state();
  state.entries.push_back(EmotionEntry{EmotionLabel::kAnger, 0.5, 0.6, 0.5, 0, 0, ""});
  CHECK_FALSE(engine.restore_state(state));
}

TEST_CASE("validate() rejects settings the equations cannot run with") {
  ModelSettings s;
  CHECK(AffectEngine::validate(s, Personality{}).ok());
  s.emotion_decay_ms = 20001;
  CHECK_FALSE(AffectEngine::validate(s, Personality{}).ok());
  s = ModelSettings{};
  s.mood_return_ms = 4500;
  CHECK_FALSE(AffectEngine::validate(s, Personality{}).ok());
  CHECK_FALSE(AffectEngine::validate(ModelSettings{}, Personality{1.2, 0, 0, 0, 0}).ok());
}
