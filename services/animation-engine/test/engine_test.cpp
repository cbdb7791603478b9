#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <map>
#include <random>

#include "test_support.h"

using namespace nadine::animation;
using namespace nadine::animation::testing;
using nadine::millis;
using nadine::Nanos;

namespace {

ResponseSegment segment(const std::string& id, std::uint32_t index, bool last, const std::string& text,
                        const std::string& category = "") {
  ResponseSegment s;
  s.response_id = id;
  s.segment_index = index;
  s.is_last_segment = last;
  s.text = text;
  s.category = category;
  return s;
}

double peak_abs(const std::vector<std::int16_t>& samples, std::size_t from = 0) {
  double peak = 0;
  for (std::size_t i = from; i < samples.size(); ++i) peak = std::max(peak, std::abs(static_cast<double>(samples[i])));
  return peak;
}

}  // namespace

TEST_CASE("a response comes out as paced audio chunks, speech events and frames") {
  auto engine = make_engine();
  REQUIRE(engine->on_response_segment(segment("r1", 0, false, "Hello, my name is Nadine.", "greeting")).ok());
  REQUIRE(engine->on_response_segment(segment("r1", 1, true, "Nice to meet you.")).ok());
  Recording rec;
  run(*engine, millis(100), seconds_to_nanos(5.0), rec);

  const auto* started0 = find_event(rec, SpeechState::kStarted, 0);
  const auto* finished0 = find_event(rec, SpeechState::kFinished, 0);
  const auto* started1 = find_event(rec, SpeechState::kStarted, 1);
  const auto* finished1 = find_event(rec, SpeechState::kFinished, 1);
  REQUIRE(started0);
  REQUIRE(finished0);
  REQUIRE(started1);
  REQUIRE(finished1);
  CHECK(started0->text == "Hello, my name is Nadine.");
  CHECK(started0->stamp == millis(100) + millis(40));  // the first tick + lip lead
  CHECK(started1->stamp == finished0->stamp);           // segments play back to back
  CHECK(started0->audio_offset_ns == 0);
  CHECK(started1->audio_offset_ns == finished0->stamp - started0->stamp);
  CHECK(finished1->is_last_segment);
  int visemes = 0;
  for (const auto& e : rec.events) visemes += e.state == SpeechState::kViseme;
  CHECK(visemes > 20);

  // Chunks: 20 ms (441 samples at 22050 Hz), contiguous stamps, never handed out more than
  // prebuffer_ms ahead of their play time.
  REQUIRE(rec.audio.size() > 50);
  std::size_t total = 0;
  for (std::size_t i = 0; i < rec.audio.size(); ++i) {
    const auto& a = rec.audio[i];
    CHECK(a.sample_rate == 22050);
    CHECK(a.seq == i);
    if (i + 1 < rec.audio.size() && rec.audio[i + 1].response_id == a.response_id) {
      const Nanos length = static_cast<Nanos>(1e9 * static_cast<double>(a.samples.size()) / 22050.0);
      CHECK(std::llabs(rec.audio[i + 1].stamp - a.stamp - length) < nadine::kNanosPerMilli / 10);
    }
    total += a.samples.size();
  }
  // Every chunk is 20 ms except the tail of each segment.
  int partial = 0;
  for (const auto& a : rec.audio) partial += a.samples.size() != 441;
  CHECK(partial <= 2);
  CHECK(rec.audio.front().samples.size() == 441);
  CHECK(rec.audio.front().stamp == started0->stamp);
  const double seconds = static_cast<double>(total) / 22050.0;
  CHECK(seconds == Approx(nadine::to_seconds(finished1->stamp - started0->stamp)).margin(0.002));

  // The greeting shows: a nod and a raised arm.
  const auto arm = static_cast<std::size_t>(channel("arm_right_raise"));
  const auto arm_left = static_cast<std::size_t>(channel("arm_left_raise"));
  float arm_peak = 0;
  for (const auto& f : rec.frames) arm_peak = std::max({arm_peak, f.values[arm], f.values[arm_left]});
  CHECK(arm_peak > 0.3f);
  CHECK(rec.frames.back().seq == rec.frames.size() - 1);
}

TEST_CASE("an interrupted sentence fades out within 200 ms") {
  auto engine = make_engine();
  REQUIRE(engine->on_response_segment(segment("r1", 0, true,
      "This is a rather long sentence that the user will talk over before it ends, so it must stop.")).ok());
  Recording before;
  Nanos t = run(*engine, 0, millis(1000), before);
  const int jaw = channel("jaw_open");
  const Nanos interrupted_at = t;
  engine->interrupt();
  Recording after;
  run(*engine, t, millis(1000), after);

  const auto* ev = find_event(after, SpeechState::kInterrupted);
  REQUIRE(ev);
  CHECK(ev->response_id == "r1");
  CHECK(find_event(after, SpeechState::kFinished) == nullptr);
  // Audio: nothing plays 200 ms after the interrupt, and what plays ramps down to silence.
  REQUIRE_FALSE(after.audio.empty());  // the fade itself
  for (const auto& a : after.audio) CHECK(a.stamp < interrupted_at + millis(200));
  const auto& last = after.audio.back();
  CHECK(peak_abs(last.samples, last.samples.size() * 3 / 4) < 1500.0);
  // Mouth: at rest by 200 ms after the interrupt, and it does not jump there.
  for (const auto& f : after.frames) {
    if (f.stamp >= interrupted_at + millis(200)) {
      CHECK(f.values[static_cast<std::size_t>(jaw)] <= 0.01f);
      CHECK(f.viseme == Viseme::kSil);
    }
  }
  float previous = before.frames.back().values[static_cast<std::size_t>(jaw)];
  for (const auto& f : after.frames) {
    CHECK(std::abs(f.values[static_cast<std::size_t>(jaw)] - previous) <= 0.45f);
    previous = f.values[static_cast<std::size_t>(jaw)];
  }
  CHECK_FALSE(engine->speaking());
}

TEST_CASE("agent status listening during speech is a barge-in; a new response replaces the old") {
  auto engine = make_engine();
  REQUIRE(engine->on_response_segment(segment("r1", 0, true, "I was just about to tell you a long story about it.")).ok());
  Recording rec;
  Nanos t = run(*engine, 0, millis(500), rec);
  engine->on_agent_status(AgentState::kListening);
  t = run(*engine, t, millis(300), rec);
  CHECK(find_event(rec, SpeechState::kInterrupted) != nullptr);

  Recording rec2;
  REQUIRE(engine->on_response_segment(segment("r2", 0, true, "First answer, which goes on for a while longer.")).ok());
  t = run(*engine, t, millis(500), rec2);
  REQUIRE(engine->on_response_segment(segment("r3", 0, true, "Second answer.")).ok());
  t = run(*engine, t, millis(3000), rec2);
  const SpeechEvent* interrupted = nullptr;
  const SpeechEvent* r3_started = nullptr;
  for (const auto& e : rec2.events) {
    if (e.state == SpeechState::kInterrupted && e.response_id == "r2") interrupted = &e;
    if (e.state == SpeechState::kStarted && e.response_id == "r3") r3_started = &e;
  }
  REQUIRE(interrupted);
  REQUIRE(r3_started);
  CHECK(r3_started->stamp - interrupted->stamp <= millis(200));
}

TEST_CASE("no channel ever leaves its range, whatever the inputs") {
  AnimationConfig config;
  config.seed = 77;
  auto engine = make_engine(config);
  const Rig& rig = engine->rig();
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<float> wide(-3.0f, 3.0f);
  const std::vector<std::string> emotions = {"happiness", "sadness", "anger", "fear", "disgust", "surprise", "neutral", "bogus"};
  const std::vector<std::string> categories = {"greeting", "farewell", "compliment", "insult", "question", "agreement",
                                               "disagreement", "thinking", "apology", "explaining", "", "nonsense"};
  const std::vector<std::string> texts = {"Hello there!", "Why?", "Maybe, maybe not.", "Bob bought a big blue balloon.", ""};
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Nanos t = 0;
  int responses = 0;
  for (int tick = 0; tick < 6000; ++tick, t += engine->tick_period()) {
    const int dice = static_cast<int>(rng() % 400);
    if (dice == 0) engine->on_affect(AffectInput{emotions[rng() % emotions.size()], wide(rng), Pad{wide(rng), wide(rng), wide(rng)}});
    if (dice == 1) engine->on_affect(AffectInput{"anger", nan, Pad{nan, nan, nan}});
    if (dice == 2) engine->on_user(UserUpdate{std::to_string(rng() % 3), rng() % 4 != 0, rng() % 2 == 0, wide(rng) * 80.0f, wide(rng) * 40.0f});
    if (dice == 3) engine->on_user(UserUpdate{"1", true, true, nan, std::numeric_limits<float>::infinity()});
    if (dice == 4) engine->on_agent_status(static_cast<AgentState>(rng() % 4));
    if (dice == 5) engine->interrupt();
    if (dice >= 6 && dice < 9) {
      const auto id = "r" + std::to_string(responses++);
      REQUIRE(engine->on_response_segment(segment(id, 0, rng() % 2 == 0, texts[rng() % texts.size()], categories[rng() % categories.size()])).ok());
    }
    const TickResult r = engine->tick(t);
    REQUIRE(r.frame.values.size() == rig.size());
    for (std::size_t c = 0; c < rig.size(); ++c) {
      const float v = r.frame.values[c];
      if (!(std::isfinite(v) && v >= rig.channels[c].min && v <= rig.channels[c].max)) {
        FAIL("tick " << tick << " channel " << rig.channels[c].name << " = " << v);
      }
    }
  }
  CHECK(responses > 20);
  // Broken inputs never freeze a layer: breathing still moves the torso afterwards.
  engine->on_affect(AffectInput{"anger", nan, Pad{nan, nan, nan}});
  const auto torso = static_cast<std::size_t>(channel("torso_lean"));
  float lo = 1.0f, hi = -1.0f;
  for (int i = 0; i < 300; ++i, t += engine->tick_period()) {
    const float v = engine->tick(t).frame.values[torso];
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  CHECK(hi - lo > 0.02f);
}

// Replays speech synthesised once: espeak-ng's wave generator carries state from one utterance to
// the next inside a process (phoneme times can move by 1 ms), so determinism of the engine is
// checked on identical speech.
class ReplaySynthesizer final : public SpeechSynthesizer {
 public:
  explicit ReplaySynthesizer(std::map<std::string, SynthesizedSpeech> speech) : speech_(std::move(speech)) {}
  nadine::Result<SynthesizedSpeech> synthesize(const std::string& text, const Prosody&, bool) override {
    const auto it = speech_.find(text);
    if (it == speech_.end()) return nadine::make_error(nadine::ErrorCode::kNotFound, "no recording of '" + text + "'");
    return it->second;
  }

 private:
  std::map<std::string, SynthesizedSpeech> speech_;
};

TEST_CASE("the engine is deterministic under a manual clock and the seed matters") {
  const std::string text = "Good morning, how are you?";
  auto espeak = EspeakSynthesizer::create();
  REQUIRE(espeak);
  auto recorded = (*espeak)->synthesize(text, Prosody{}, false);
  REQUIRE(recorded);
  auto record = [&](std::uint64_t seed) {
    AnimationConfig config;
    config.seed = seed;
    const Rig rig = nadine_rig();
    auto gestures = GestureLibrary::load_dir(source_path("configs/gestures"), rig);
    auto made = AnimationEngine::create(config, rig, std::move(gestures),
                                        std::make_unique<ReplaySynthesizer>(std::map<std::string, SynthesizedSpeech>{{text, *recorded}}));
    REQUIRE(made);
    auto engine = std::move(made).value();
    engine->on_user(UserUpdate{"u1", true, true, 12.0f, 3.0f});
    engine->on_affect(AffectInput{"happiness", 0.7f, Pad{0.3f, 0.2f, 0.0f}});
    REQUIRE(engine->on_response_segment(segment("r1", 0, true, text, "greeting")).ok());
    Recording rec;
    run(*engine, 0, millis(4000), rec);
    return rec;
  };
  const auto a = record(5), b = record(5), c = record(6);
  REQUIRE(a.frames.size() == b.frames.size());
  bool differs = false;
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    REQUIRE(a.frames[i].values == b.frames[i].values);
    differs = differs || a.frames[i].values != c.frames[i].values;
  }
  CHECK(differs);
  REQUIRE(a.audio.size() == b.audio.size());
  for (std::size_t i = 0; i < a.audio.size(); ++i) {
    CHECK(a.audio[i].stamp == b.audio[i].stamp);
    CHECK(a.audio[i].samples == b.audio[i].samples);
  }
  REQUIRE(a.events.size() == b.events.size());
  for (std::size_t i = 0; i < a.events.size(); ++i) CHECK(a.events[i].stamp == b.events[i].stamp);
}

TEST_CASE("a low-arousal mood speaks slower and lower, a high-arousal one faster") {
  auto engine = make_engine();
  const Prosody neutral = engine->current_prosody();
  engine->on_affect(AffectInput{"sadness", 0.5f, Pad{-0.5f, -0.8f, -0.2f}});
  const Prosody calm = engine->current_prosody();
  engine->on_affect(AffectInput{"happiness", 0.5f, Pad{0.5f, 0.8f, 0.2f}});
  const Prosody excited = engine->current_prosody();
  CHECK(calm.rate_wpm < neutral.rate_wpm);
  CHECK(calm.pitch < neutral.pitch);
  CHECK(excited.rate_wpm > neutral.rate_wpm);
  // And the audio of a calm segment is longer.
  auto duration = [&](Pad mood) {
    auto e = make_engine();
    e->on_affect(AffectInput{"neutral", 0.0f, mood});
    REQUIRE(e->on_response_segment(segment("r", 0, true, "I will tell you about the weather today.")).ok());
    Recording rec;
    run(*e, 0, millis(6000), rec);
    const auto* s = find_event(rec, SpeechState::kStarted);
    const auto* f = find_event(rec, SpeechState::kFinished);
    REQUIRE(s);
    REQUIRE(f);
    return f->stamp - s->stamp;
  };
  CHECK(duration(Pad{0, -0.9f, 0}) > duration(Pad{0, 0.9f, 0}));
}

TEST_CASE("the face shows the affect state and the eyes find the user while speaking") {
  auto engine = make_engine();
  engine->on_affect(AffectInput{"happiness", 0.8f, {}});
  engine->on_user(UserUpdate{"u3", true, true, -20.0f, 0.0f});
  REQUIRE(engine->on_response_segment(segment("r1", 0, true, "I am so happy to see you again, it has been a while!")).ok());
  Recording rec;
  run(*engine, 0, millis(6000), rec);
  const auto corner = static_cast<std::size_t>(channel("lip_corner_left"));
  const auto cheek = static_cast<std::size_t>(channel("cheek_raise"));
  int smiling = 0, speaking_frames = 0;
  const auto* started = find_event(rec, SpeechState::kStarted);
  const auto* finished = find_event(rec, SpeechState::kFinished);
  REQUIRE(started);
  REQUIRE(finished);
  for (const auto& f : rec.frames) {
    if (f.stamp < started->stamp + millis(400) || f.stamp > finished->stamp) continue;
    ++speaking_frames;
    smiling += f.values[corner] > 0.3f && f.values[cheek] > 0.3f;  // the smile survives speech
  }
  CHECK(smiling == speaking_frames);
  // For the end of the turn the robot looks at the user.
  const auto& rig = engine->rig();
  int end_frames = 0;
  for (const auto& f : rec.frames) {
    if (f.stamp < finished->stamp - millis(450) || f.stamp > finished->stamp - millis(40)) continue;
    auto deg = [&](const char* name) {
      const auto i = static_cast<std::size_t>(channel(name));
      return f.values[i] * rig.channels[i].range_deg;
    };
    CHECK(deg("eye_yaw") + deg("head_yaw") == Approx(-20.0).margin(2.0));
    ++end_frames;
  }
  CHECK(end_frames >= 15);
}

TEST_CASE("bad segments are refused without disturbing the engine") {
  AnimationConfig config;
  config.speech.max_text_chars = 20;
  auto engine = make_engine(config);
  auto status = engine->on_response_segment(segment("r1", 0, true, std::string(50, 'a')));
  REQUIRE_FALSE(status.ok());
  CHECK(status.error().code == nadine::ErrorCode::kInvalidArgument);
  CHECK(engine->on_response_segment(segment("r2", 0, true, "   ")).ok());  // nothing to say: no speech
  Recording rec;
  run(*engine, 0, millis(500), rec);
  CHECK(rec.audio.empty());
  CHECK(rec.events.empty());
}

TEST_CASE("the audio sink's playback start re-anchors the visemes") {
  auto engine = make_engine();
  REQUIRE(engine->on_response_segment(segment("r1", 0, true, "Mama made maple muffins.")).ok());
  Recording rec;
  Nanos t = run(*engine, 0, millis(40), rec);
  const auto* started = find_event(rec, SpeechState::kStarted);
  REQUIRE(started);
  // The device really started playing 100 ms later than planned.
  engine->on_playback_started("r1", started->stamp + millis(100));
  Recording later;
  run(*engine, t, millis(4000), later);
  const auto* finished = find_event(later, SpeechState::kFinished);
  REQUIRE(finished);
  Recording reference;
  auto plain = make_engine();
  REQUIRE(plain->on_response_segment(segment("r1", 0, true, "Mama made maple muffins.")).ok());
  run(*plain, 0, millis(4000), reference);
  // (± 2 ms: espeak's PCM length can vary by a sample between two syntheses in one process.)
  CHECK(nadine::to_millis(finished->stamp - find_event(reference, SpeechState::kFinished)->stamp) == Approx(100.0).margin(2.0));
}
