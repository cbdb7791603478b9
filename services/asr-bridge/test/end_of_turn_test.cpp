// The end-of-turn decision (text, prosody, rate -> silence), the YIN pitch tracker on synthetic
// voices, and the pipeline's tentative / cancelled / confirmed finals on audio time.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "nadine/asr/end_of_turn.h"
#include "nadine/asr/pitch_tracker.h"
#include "test_audio.h"

using namespace nadine;
using namespace nadine::asr;
using namespace nadine::asr::test;

namespace {

constexpr Nanos ms(std::int64_t v) { return millis(v); }

// A glottal-pulse-like voice: harmonics 1..8 with 1/k amplitudes, f0 gliding linearly from
// `from_hz` to `to_hz`, at -20 dBFS-ish.
std::vector<float> voice(double seconds, double from_hz, double to_hz, std::uint32_t rate = 16000) {
  std::vector<float> out(static_cast<std::size_t>(seconds * rate));
  double phase = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double t = static_cast<double>(i) / out.size();
    const double f0 = from_hz + (to_hz - from_hz) * t;
    phase += 2 * std::numbers::pi * f0 / rate;
    double v = 0;
    for (int k = 1; k <= 8; ++k) v += std::sin(k * phase) / k;
    out[i] = static_cast<float>(0.05 * v);
  }
  return out;
}

PitchSummary track(const std::vector<float>& audio, PitchConfig config = {}) {
  PitchTracker tracker(config, 16000);
  const std::size_t frame = 320;
  Nanos stamp = 0;
  for (std::size_t at = 0; at + frame <= audio.size(); at += frame, stamp += ms(20))
    tracker.push(audio.data() + at, frame, stamp);
  return tracker.summary(stamp);
}

EndOfTurnConfig adaptive() {
  EndOfTurnConfig c;
  c.mode = "adaptive";
  return c;
}

PitchSummary trend(PitchTrend t) {
  PitchSummary p;
  p.trend = t;
  return p;
}

// A backend whose partial hypothesis is scripted: the text it "heard" so far.
class ScriptedBackend final : public AsrBackend {
 public:
  std::string name() const override { return "scripted"; }
  Status begin_utterance() override { return {}; }
  Status feed(const float*, std::size_t) override { return {}; }
  std::optional<std::string> partial() override { return partial_text; }
  Result<Transcript> end_utterance() override { return Transcript{final_text, 0.9, name()}; }
  void cancel() override {}
  std::string partial_text = "thank you very much";
  std::string final_text = "thank you very much";
};

struct Rig {
  AsrConfig config;
  ScriptedBackend* backend = nullptr;
  std::unique_ptr<AsrPipeline> pipeline;
  explicit Rig(AsrConfig c) : config(std::move(c)) {
    config.partial_interval_ms = 0;
    // The synthetic voice says nothing about a speaking rate; the rate's scaling has its table.
    config.end_of_turn.min_rate_factor = config.end_of_turn.max_rate_factor = 1;
    auto b = std::make_unique<ScriptedBackend>();
    backend = b.get();
    pipeline = std::make_unique<AsrPipeline>(config, std::move(b), std::make_unique<EnergyVad>(config.energy, 16000),
                                             "eot");
  }
};

// Quiet noise with the synthetic voice (falling f0, so a statement's end) in the given intervals.
audio::PcmAudio speech_at(double total_s, std::vector<std::pair<double, double>> spans, double from_hz = 180,
                          double to_hz = 120) {
  std::mt19937 rng(11);
  audio::PcmAudio a;
  a.format = {16000, 1};
  append_noise(a, total_s, -70, rng);
  for (auto [s, e] : spans) {
    const auto v = voice(e - s, from_hz, to_hz);
    for (std::size_t i = 0; i < v.size(); ++i) {
      auto& sample = a.samples[static_cast<std::size_t>(s * 16000) + i];
      sample = static_cast<std::int16_t>(std::clamp(sample + v[i] * 32768.0f, -32768.0f, 32767.0f));
    }
  }
  return a;
}

std::vector<std::string> states(const Run& run) {
  std::vector<std::string> out;
  for (const auto& p : run.partials) out.push_back(p.turn_state);
  return out;
}

}  // namespace

TEST_CASE("transcripts are classified as complete, question or unfinished", "[endpoint][eot]") {
  struct Row {
    const char* text;
    TextCue cue;
  };
  const Row rows[] = {
      {"", TextCue::kUnknown},
      {"   ", TextCue::kUnknown},
      {"thank you very much", TextCue::kComplete},
      {"my name is peter", TextCue::kComplete},
      {"I like tea.", TextCue::kComplete},
      {"where do you live", TextCue::kQuestion},
      {"are you a robot", TextCue::kQuestion},
      {"you are a robot?", TextCue::kQuestion},
      {"i went to the market and", TextCue::kIncomplete},
      {"it was raining so", TextCue::kIncomplete},
      {"i stayed home because", TextCue::kIncomplete},
      {"i like it but", TextCue::kIncomplete},
      {"i was thinking um", TextCue::kIncomplete},
      {"we drove to the", TextCue::kIncomplete},
      {"my favourite colour is", TextCue::kIncomplete},
      {"I went home,", TextCue::kIncomplete},
      {"what about", TextCue::kIncomplete},
      {"no", TextCue::kComplete},
      {"well", TextCue::kComplete},
      {"AND", TextCue::kIncomplete},
      // A subordinate clause or a short phrase waits for the rest of the sentence.
      {"when i was young", TextCue::kIncomplete},
      {"if it rains tomorrow", TextCue::kIncomplete},
      {"before i forget", TextCue::kIncomplete},
      {"after lunch", TextCue::kIncomplete},
      {"in the morning", TextCue::kIncomplete},
      {"last summer", TextCue::kIncomplete},
      {"to be honest", TextCue::kIncomplete},
      {"my sister", TextCue::kIncomplete},
      {"if it rains tomorrow we will stay at home", TextCue::kComplete},
      {"in the morning i drink coffee", TextCue::kComplete},
      {"When I was young.", TextCue::kComplete},
      {"when is breakfast", TextCue::kQuestion},
      {"where is the station", TextCue::kQuestion},
      {"how much is it", TextCue::kQuestion},
      {"what about tomorrow", TextCue::kQuestion},
      {"why", TextCue::kQuestion},
  };
  for (const auto& row : rows) {
    INFO(row.text);
    CHECK(classify_transcript(row.text) == row.cue);
  }
}

TEST_CASE("the silence that ends a turn follows text, pitch and rate", "[endpoint][eot]") {
  const EndOfTurnConfig c = adaptive();  // 200 complete, 500 neutral, 1100 unfinished, 160 .. 2000
  struct Row {
    const char* text;
    PitchTrend pitch;
    double rate;
    std::uint32_t silence_ms;
  };
  const Row rows[] = {
      {"thank you very much", PitchTrend::kFalling, 0, 200},
      {"thank you very much", PitchTrend::kUnknown, 0, 200},
      {"thank you very much", PitchTrend::kLevel, 0, 500},
      {"thank you very much", PitchTrend::kRising, 0, 500},
      {"are you a robot", PitchTrend::kRising, 0, 200},
      {"where do you live", PitchTrend::kFalling, 0, 200},
      {"are you a robot", PitchTrend::kLevel, 0, 500},
      {"i went to the market and", PitchTrend::kFalling, 0, 1100},
      {"i went to the market and", PitchTrend::kRising, 0, 1100},
      {"", PitchTrend::kFalling, 0, 200},
      {"", PitchTrend::kLevel, 0, 500},
      {"", PitchTrend::kUnknown, 0, 500},
      // Rate: reference 4 syllables/s; a 2/s speaker gets x1.5 (the cap), a 5/s speaker x0.8.
      {"thank you very much", PitchTrend::kLevel, 2.0, 750},
      {"thank you very much", PitchTrend::kLevel, 3.2, 625},
      {"thank you very much", PitchTrend::kLevel, 5.0, 400},
      {"thank you very much", PitchTrend::kLevel, 10.0, 400},
      {"thank you very much", PitchTrend::kFalling, 10.0, 160},  // never below decide_after_ms
      {"i was going to", PitchTrend::kLevel, 2.0, 1650},
  };
  for (const auto& row : rows) {
    INFO(row.text << " / " << to_string(row.pitch) << " / " << row.rate);
    TurnCues cues;
    cues.text = row.text;
    cues.pitch = trend(row.pitch);
    cues.syllables_per_s = row.rate;
    CHECK(decide_end_of_turn(c, 600, cues).silence_ms == row.silence_ms);
  }
  TurnCues slow;
  slow.text = "and so";
  slow.syllables_per_s = 1.0;
  EndOfTurnConfig capped = c;
  capped.max_rate_factor = 3;
  capped.max_silence_ms = 1500;
  CHECK(decide_end_of_turn(capped, 600, slow).silence_ms == 1500);
}

TEST_CASE("fixed mode ignores every cue", "[endpoint][eot]") {
  EndOfTurnConfig c;  // fixed by default
  for (const char* text : {"", "thank you", "and"}) {
    TurnCues cues;
    cues.text = text;
    cues.pitch = trend(PitchTrend::kFalling);
    cues.syllables_per_s = 2;
    const auto d = decide_end_of_turn(c, 600, cues);
    CHECK(d.silence_ms == 600);
    CHECK(std::string(d.reason) == "fixed");
  }
}

TEST_CASE("syllables and the speaker's rate", "[endpoint][eot]") {
  CHECK(count_syllables("") == 0);
  CHECK(count_syllables("hello") == 2);
  CHECK(count_syllables("thank you very much") == 5);
  CHECK(count_syllables("I like tea") == 3);
  SpeakingRate rate(0.5);
  CHECK(rate.current("hi", 0.3) == 0);                 // too little to say
  CHECK(rate.current("thank you very much", 1.25) == Approx(4.0));
  rate.end_turn("thank you very much", 1.25);           // 4 syllables/s
  CHECK(rate.mean() == Approx(4.0));
  CHECK(rate.current("hi", 0.3) == Approx(4.0));        // the mean when this turn says nothing
  CHECK(rate.current("thank you very much", 2.5) == Approx(3.0));  // 0.5*2 + 0.5*4
  rate.end_turn("thank you very much", 2.5);
  CHECK(rate.mean() == Approx(3.0));
}

TEST_CASE("YIN finds the pitch of a harmonic voice and of a pure tone", "[eot][pitch]") {
  PitchTracker tracker(PitchConfig{}, 16000);
  for (double f0 : {80.0, 120.0, 200.0, 310.0}) {
    INFO(f0);
    const auto v = voice(0.05, f0, f0);
    const auto hz = tracker.estimate(v.data(), v.size());
    REQUIRE(hz);
    CHECK(*hz == Approx(f0).epsilon(0.02));
  }
  std::vector<float> tone(800);
  for (std::size_t i = 0; i < tone.size(); ++i) tone[i] = static_cast<float>(0.3 * std::sin(2 * std::numbers::pi * 150 * i / 16000.0));
  REQUIRE(tracker.estimate(tone.data(), tone.size()));
  CHECK(*tracker.estimate(tone.data(), tone.size()) == Approx(150).epsilon(0.02));
  std::mt19937 rng(3);
  std::normal_distribution<float> gauss(0, 0.1f);
  std::vector<float> noise(800);
  for (auto& s : noise) s = gauss(rng);
  CHECK_FALSE(tracker.estimate(noise.data(), noise.size()));
  std::vector<float> silence(800, 0.0f);
  CHECK_FALSE(tracker.estimate(silence.data(), silence.size()));
}

TEST_CASE("the pitch trend before a pause: falling, level, rising, or no verdict", "[eot][pitch]") {
  struct Row {
    double from, to;
    PitchTrend trend;
  };
  // 0.4 s windows: 180 -> 120 Hz is -7 semitones in 0.4 s (-17.5 st/s); 135 -> 120 Hz -5.1 st/s.
  const Row rows[] = {
      {180, 120, PitchTrend::kFalling}, {135, 120, PitchTrend::kFalling}, {150, 150, PitchTrend::kLevel},
      {150, 155, PitchTrend::kLevel},   {120, 180, PitchTrend::kRising},  {220, 260, PitchTrend::kRising},
  };
  for (const auto& row : rows) {
    INFO(row.from << " -> " << row.to);
    const PitchSummary s = track(voice(0.4, row.from, row.to));
    CHECK(s.trend == row.trend);
    CHECK(s.voiced_ms >= 300);
  }
  std::mt19937 rng(5);
  std::normal_distribution<float> gauss(0, 0.1f);
  std::vector<float> noise(6400);
  for (auto& s : noise) s = gauss(rng);
  CHECK(track(noise).trend == PitchTrend::kUnknown);  // whispering / noise: no verdict
  CHECK(track(voice(0.08, 150, 120)).trend == PitchTrend::kUnknown);  // too little voiced audio
}

TEST_CASE("adaptive mode ends a complete, falling turn after the short silence", "[endpoint][eot]") {
  AsrConfig c;
  c.end_of_turn.mode = "adaptive";
  Rig rig(c);
  const Run run = play(*rig.pipeline, speech_at(3.0, {{1.0, 2.0}}));
  REQUIRE(run.finals.size() == 1);
  CHECK(run.finals[0].end == ms(2000));
  CHECK(run.final_emitted_at[0] == ms(2200));
  CHECK(run.finals[0].turn_state == "confirmed");
  CHECK(run.finals[0].end_silence_ms == 200);
  CHECK(run.finals[0].end_reason == "complete, falling pitch");
  CHECK(run.partials.empty());  // not speculative: no tentative final
}

TEST_CASE("adaptive mode holds the turn open over a pause after an unfinished sentence", "[endpoint][eot]") {
  AsrConfig c;
  c.end_of_turn.mode = "adaptive";
  Rig rig(c);
  rig.backend->partial_text = "i went to the market and";
  // A 900 ms pause: fixed 600 ms would cut it in two; "and" asks for 1100 ms.
  const Run run = play(*rig.pipeline, speech_at(5.0, {{0.5, 1.5}, {2.4, 3.2}}));
  REQUIRE(run.finals.size() == 1);
  CHECK(run.finals[0].start == ms(500));
  CHECK(run.finals[0].end == ms(3200));

  AsrConfig f;
  Rig fixed(f);
  fixed.backend->partial_text = "i went to the market and";
  CHECK(play(*fixed.pipeline, speech_at(5.0, {{0.5, 1.5}, {2.4, 3.2}})).finals.size() == 2);
}

TEST_CASE("a level pitch after a complete sentence waits the neutral silence", "[endpoint][eot]") {
  AsrConfig c;
  c.end_of_turn.mode = "adaptive";
  Rig rig(c);
  const Run run = play(*rig.pipeline, speech_at(3.0, {{1.0, 2.0}}, 150, 150));
  REQUIRE(run.finals.size() == 1);
  CHECK(run.final_emitted_at[0] == ms(2500));
  CHECK(run.finals[0].end_reason == "complete, pitch not falling");
}

TEST_CASE("speculative: a tentative final at the candidate end, then the confirmed one", "[endpoint][eot]") {
  AsrConfig c;
  c.end_of_turn.speculative = true;  // fixed 600 ms: tentative at 160 ms, confirmed at 600 ms
  Rig rig(c);
  const Run run = play(*rig.pipeline, speech_at(3.0, {{1.0, 2.0}}));
  REQUIRE(run.partials.size() == 1);
  CHECK(run.partials[0].turn_state == "tentative");
  CHECK(run.partials[0].text == "thank you very much");
  CHECK(run.partials[0].end == ms(2000));
  CHECK(run.partials[0].end_silence_ms == 600);
  REQUIRE(run.finals.size() == 1);
  CHECK(run.finals[0].utterance_id == run.partials[0].utterance_id);
  CHECK(run.finals[0].turn_state == "confirmed");
  CHECK(run.final_emitted_at[0] == ms(2600));
  CHECK(rig.pipeline->stats().tentatives == 1);
  CHECK(rig.pipeline->stats().cancelled == 0);
}

TEST_CASE("speculative: speech after the candidate end cancels the tentative final", "[endpoint][eot]") {
  AsrConfig c;
  c.end_of_turn.speculative = true;
  Rig rig(c);
  rig.backend->final_text = "thank you very much indeed";
  // A 400 ms pause: a tentative at 160 ms, cancelled when the voice comes back, and one turn.
  const Run run = play(*rig.pipeline, speech_at(4.0, {{0.5, 1.5}, {1.9, 2.6}}));
  CHECK(states(run) == std::vector<std::string>{"tentative", "cancelled", "tentative"});
  REQUIRE(run.finals.size() == 1);
  CHECK(run.finals[0].text == "thank you very much indeed");
  for (const auto& p : run.partials) CHECK(p.utterance_id == run.finals[0].utterance_id);
  CHECK(run.partials[1].text.empty());
  CHECK(rig.pipeline->stats().tentatives == 2);
  CHECK(rig.pipeline->stats().cancelled == 1);
}

TEST_CASE("speculative: a tentative turn the recogniser then finds empty is withdrawn", "[endpoint][eot]") {
  AsrConfig c;
  c.end_of_turn.speculative = true;
  Rig rig(c);
  rig.backend->final_text = "";
  const Run run = play(*rig.pipeline, speech_at(3.0, {{1.0, 2.0}}));
  CHECK(run.finals.empty());
  CHECK(states(run) == std::vector<std::string>{"tentative", "cancelled"});
}

TEST_CASE("no tentative final when the decision ends the turn on the spot", "[endpoint][eot]") {
  AsrConfig c;
  c.end_of_turn.mode = "adaptive";
  c.end_of_turn.speculative = true;
  c.end_of_turn.complete_silence_ms = 160;  // = decide_after_ms
  Rig rig(c);
  const Run run = play(*rig.pipeline, speech_at(3.0, {{1.0, 2.0}}));
  CHECK(run.partials.empty());
  REQUIRE(run.finals.size() == 1);
  CHECK(run.final_emitted_at[0] == ms(2160));
}

TEST_CASE("end-of-turn config: defaults, and bad values name their key", "[config][eot]") {
  auto read = [](const std::string& yaml) {
    auto root = ConfigNode::parse(yaml);
    return read_asr_config(root.child("asr"));
  };
  auto file = ConfigNode::load_file(std::string(NADINE_SOURCE_DIR) + "/services/asr-bridge/config.yaml", false);
  const AsrConfig from_file = read_asr_config(file.child("asr"));
  const EndOfTurnConfig d;
  CHECK(from_file.end_of_turn.mode == d.mode);
  CHECK(from_file.end_of_turn.speculative == d.speculative);
  CHECK(from_file.end_of_turn.decide_after_ms == d.decide_after_ms);
  CHECK(from_file.end_of_turn.complete_silence_ms == d.complete_silence_ms);
  CHECK(from_file.end_of_turn.neutral_silence_ms == d.neutral_silence_ms);
  CHECK(from_file.end_of_turn.incomplete_silence_ms == d.incomplete_silence_ms);
  CHECK(from_file.end_of_turn.max_silence_ms == d.max_silence_ms);
  CHECK(from_file.end_of_turn.reference_syllables_per_s == d.reference_syllables_per_s);
  CHECK(from_file.end_of_turn.pitch.window_ms == d.pitch.window_ms);
  CHECK(from_file.end_of_turn.pitch.falling_st_per_s == d.pitch.falling_st_per_s);
  const AsrConfig ok = read("asr:\n  endpoint:\n    mode: adaptive\n    speculative: true\n    complete_silence_ms: 250\n");
  CHECK(ok.end_of_turn.mode == "adaptive");
  CHECK(ok.end_of_turn.speculative);
  CHECK(ok.end_of_turn.complete_silence_ms == 250);
  CHECK_THROWS_WITH(read("asr:\n  endpoint:\n    mode: clever\n"), Catch::Contains("asr.endpoint.mode"));
  CHECK_THROWS_WITH(read("asr:\n  endpoint:\n    decide_after_ms: 700\n"), Catch::Contains("asr.endpoint.decide_after_ms"));
  CHECK_THROWS_WITH(read("asr:\n  endpoint:\n    complete_silence_ms: 600\n"),
                    Catch::Contains("asr.endpoint.neutral_silence_ms"));
  CHECK_THROWS_WITH(read("asr:\n  endpoint:\n    incomplete_silence_ms: 3000\n"),
                    Catch::Contains("asr.endpoint.max_silence_ms"));
  CHECK_THROWS_WITH(read("asr:\n  endpoint:\n    pitch:\n      min_hz: 300\n      max_hz: 200\n"),
                    Catch::Contains("asr.endpoint.pitch.max_hz"));
  CHECK_THROWS_WITH(read("asr:\n  endpoint:\n    rate:\n      max_factor: 0.5\n"),
                    Catch::Contains("asr.endpoint.rate.max_factor"));
  CHECK_THROWS_WITH(read("asr:\n  endpoint:\n    pitch:\n      colour: 1\n"), Catch::Contains("unknown key"));
}
