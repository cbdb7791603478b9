// End-of-turn timing on synthetic speech-and-silence signals, checked to the frame on audio time.
#include <catch2/catch.hpp>

#include "test_audio.h"

using namespace nadine;
using namespace nadine::asr;
using namespace nadine::asr::test;

namespace {

struct Rig {
  AsrConfig config;
  RecordingBackend* backend = nullptr;
  std::unique_ptr<AsrPipeline> pipeline;

  explicit Rig(AsrConfig c = AsrConfig{}) : config(std::move(c)) {
    config.partial_interval_ms = 0;
    auto b = std::make_unique<RecordingBackend>("okay");
    backend = b.get();
    pipeline = std::make_unique<AsrPipeline>(config, std::move(b), std::make_unique<EnergyVad>(config.energy, 16000),
                                             "test");
  }
};

// Quiet room noise, with "speech" (loud noise) in the given [start, end) second intervals.
audio::PcmAudio bursts(double total_s, std::vector<std::pair<double, double>> speech, std::uint32_t rate = 16000) {
  std::mt19937 rng(7);
  audio::PcmAudio a;
  a.format = {rate, 1};
  append_noise(a, total_s, -70, rng);
  std::normal_distribution<double> loud(0.0, 32768.0 * 0.1);  // -20 dBFS
  for (auto [s, e] : speech)
    for (auto i = static_cast<std::size_t>(s * rate); i < static_cast<std::size_t>(e * rate); ++i)
      a.samples[i] = static_cast<std::int16_t>(std::clamp(loud(rng), -32768.0, 32767.0));
  return a;
}

constexpr Nanos ms(std::int64_t v) { return millis(v); }

}  // namespace

TEST_CASE("a turn ends exactly end_silence_ms after the last speech frame", "[endpoint]") {
  Rig rig;
  const Run run = play(*rig.pipeline, bursts(3.5, {{1.0, 2.0}}));
  REQUIRE(run.finals.size() == 1);
  CHECK(run.finals[0].start == ms(1000));
  CHECK(run.finals[0].end == ms(2000));
  CHECK(run.final_emitted_at[0] == ms(2600));  // 2.0 s + 600 ms of silence, not a frame later
  CHECK(run.finals[0].text == "okay");
  REQUIRE(run.activity.size() == 2);
  CHECK(run.activity[0].speaking);
  CHECK(run.activity[0].stamp == ms(1000));
  CHECK_FALSE(run.activity[1].speaking);
  CHECK(run.activity[1].stamp == ms(2000));
  // Pre-roll (300 ms) + speech + the 600 ms that ended it: 0.7 s .. 2.6 s at 16 kHz.
  CHECK(rig.backend->last_audio.size() == 1900 * 16);
}

TEST_CASE("the end-of-turn silence follows the configured value", "[endpoint]") {
  AsrConfig c;
  c.endpoint.end_silence_ms = 800;
  Rig rig(c);
  const Run run = play(*rig.pipeline, bursts(3.5, {{1.0, 2.0}}));
  REQUIRE(run.final_emitted_at.size() == 1);
  CHECK(run.final_emitted_at[0] == ms(2800));
}

TEST_CASE("onset is placed on the frame where speech begins, even mid-frame", "[endpoint]") {
  Rig rig;
  const Run run = play(*rig.pipeline, bursts(3.5, {{1.01, 2.0}}));
  REQUIRE(run.finals.size() == 1);
  CHECK(run.finals[0].start == ms(1000));  // frames are 20 ms; the frame [1.00, 1.02) is half speech
}

TEST_CASE("a pause shorter than the end silence keeps one turn, a longer one splits it", "[endpoint]") {
  {
    Rig rig;
    const Run run = play(*rig.pipeline, bursts(4.0, {{0.5, 1.2}, {1.6, 2.2}}));  // 400 ms pause
    REQUIRE(run.finals.size() == 1);
    CHECK(run.finals[0].start == ms(500));
    CHECK(run.finals[0].end == ms(2200));
  }
  {
    Rig rig;
    const Run run = play(*rig.pipeline, bursts(4.0, {{0.5, 1.2}, {1.9, 2.5}}));  // 700 ms pause
    REQUIRE(run.finals.size() == 2);
    CHECK(run.finals[0].end == ms(1200));
    CHECK(run.finals[1].start == ms(1900));
    CHECK(run.finals[0].utterance_id != run.finals[1].utterance_id);
  }
}

TEST_CASE("a burst shorter than the minimum utterance is not sent to the recogniser", "[endpoint]") {
  Rig rig;
  const Run run = play(*rig.pipeline, bursts(2.5, {{1.0, 1.2}}));
  CHECK(run.finals.empty());
  CHECK(rig.pipeline->stats().discarded == 1);
  CHECK(rig.backend->ended == 0);
  CHECK(rig.backend->cancelled == 1);
  REQUIRE(run.activity.size() == 2);  // it was heard, just not as words
}

TEST_CASE("a click shorter than the onset opens no turn at all", "[endpoint]") {
  Rig rig;
  const Run run = play(*rig.pipeline, bursts(2.0, {{1.0, 1.06}}));
  CHECK(run.activity.empty());
  CHECK(rig.backend->begun == 0);
}

TEST_CASE("a turn that never pauses is cut at max_utterance_ms", "[endpoint]") {
  AsrConfig c;
  c.endpoint.max_utterance_ms = 3000;
  Rig rig(c);
  const Run run = play(*rig.pipeline, bursts(6.0, {{1.0, 5.5}}));
  REQUIRE(run.finals.size() >= 1);
  CHECK(run.final_emitted_at[0] == ms(4000));
  CHECK(run.finals[0].start == ms(1000));
}

TEST_CASE("48 kHz stereo capture is resampled and ends the turn on the same frame", "[endpoint]") {
  Rig rig;
  audio::PcmAudio mono = bursts(3.5, {{1.0, 2.0}}, 48000);
  audio::PcmAudio stereo;
  stereo.format = {48000, 2};
  for (auto s : mono.samples) {
    stereo.samples.push_back(s);
    stereo.samples.push_back(s);
  }
  const Run run = play(*rig.pipeline, stereo);
  REQUIRE(run.finals.size() == 1);
  CHECK(run.finals[0].start == ms(1000));
  CHECK(run.finals[0].end == ms(2000));
  // The resampler's look-ahead is 1 ms, so the deciding frame completes one chunk later at most.
  CHECK(run.final_emitted_at[0] >= ms(2600));
  CHECK(run.final_emitted_at[0] <= ms(2620));
}

TEST_CASE("seq gaps are counted and the stream re-anchors on the next stamp", "[endpoint]") {
  Rig rig;
  audio::AudioChunk chunk;
  chunk.mic_id = 0;
  chunk.sample_rate = 16000;
  chunk.channels = 1;
  chunk.samples.assign(320, 0);
  for (std::uint64_t seq : {0, 1, 2, 5, 6}) {
    chunk.seq = seq;
    chunk.stamp = ms(20) * static_cast<Nanos>(seq);
    (void)rig.pipeline->on_audio(chunk);
  }
  CHECK(rig.pipeline->stats().missing_chunks == 2);
  CHECK(rig.pipeline->audio_time() == ms(140));
  chunk.mic_id = 7;
  (void)rig.pipeline->on_audio(chunk);
  CHECK(rig.pipeline->stats().foreign_chunks == 1);
  chunk.mic_id = 0;
  chunk.channels = 0;
  CHECK(rig.pipeline->on_audio(chunk).empty());
  CHECK(rig.pipeline->stats().malformed_chunks == 1);
}
