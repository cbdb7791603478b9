#include <catch2/catch.hpp>

#include <cmath>

#include "test_support.h"

using namespace nadine::animation;
using namespace nadine::animation::testing;
using nadine::millis;
using nadine::Nanos;

namespace {

struct Spoken {
  Recording rec;
  SynthesizedSpeech speech;  // the same synthesis the engine did
  VisemeTimeline timeline;
  Nanos anchor = 0;
  Nanos lead = 0;
};

Spoken speak(const std::string& text, int tick_hz = 50) {
  AnimationConfig config;
  config.tick_hz = tick_hz;
  auto engine = make_engine(config);
  Spoken out;
  auto synth = EspeakSynthesizer::create();
  REQUIRE(synth);
  auto speech = (*synth)->synthesize(text, engine->current_prosody(), false);
  REQUIRE(speech);
  out.speech = *speech;
  out.timeline = build_viseme_timeline(out.speech.phonemes, out.speech.duration_ms());
  REQUIRE(engine->on_response_segment({"r1", 0, true, text, "", "", "", 0.0f}).ok());
  run(*engine, millis(1000), seconds_to_nanos(out.speech.duration_ms() / 1000.0 + 1.0), out.rec);
  const auto* started = find_event(out.rec, SpeechState::kStarted);
  REQUIRE(started);
  out.anchor = started->stamp;
  out.lead = static_cast<Nanos>(engine->rig().lip_lead_ms * 1e6);
  return out;
}

}  // namespace

TEST_CASE("viseme onsets in the frames lie within 20 ms of espeak's phoneme times") {
  for (int hz : {50, 100}) {
    INFO("tick " << hz << " Hz");
    const Spoken s = speak("The rainbow is a division of white light into many beautiful colors.", hz);
    int checked = 0;
    const double frame_ms = 1000.0 / hz;
    for (std::size_t k = 0; k < s.timeline.keys.size(); ++k) {
      const auto& key = s.timeline.keys[k];
      if (key.end_ms - key.start_ms < frame_ms) continue;  // shorter than a frame: may fall between two
      if (k > 0 && s.timeline.keys[k - 1].viseme == key.viseme) continue;  // no visible onset
      // The mouth leads the audio by lip_lead_ms.
      const Nanos expected = s.anchor + static_cast<Nanos>(key.start_ms * 1e6) - s.lead;
      const Frame* onset = nullptr;
      for (const auto& f : s.rec.frames) {
        if (f.stamp >= expected - millis(20) && f.viseme == key.viseme) {
          onset = &f;
          break;
        }
      }
      INFO("key " << k << " " << key.phoneme << " → " << viseme_name(key.viseme) << " at " << key.start_ms << " ms");
      REQUIRE(onset != nullptr);
      CHECK(std::abs(nadine::to_millis(onset->stamp - expected)) <= 20.0);
      ++checked;
    }
    CHECK(checked > 20);
  }
}

TEST_CASE("every bilabial closes the lips for at least two frames") {
  const Spoken s = speak("Bob may buy a map, maybe, but probably by complete improbable pomp.");
  const int jaw = channel("jaw_open");
  int bilabials = 0;
  for (const auto& key : s.timeline.keys) {
    if (key.viseme != Viseme::kPP) continue;
    ++bilabials;
    const Nanos from = s.anchor + static_cast<Nanos>(key.start_ms * 1e6) - s.lead - millis(20);
    const Nanos to = from + millis(20 + 40 + 40);
    int closed = 0, best = 0;
    for (const auto& f : s.rec.frames) {
      if (f.stamp < from || f.stamp > to) continue;
      closed = f.values[static_cast<std::size_t>(jaw)] <= 0.02f ? closed + 1 : 0;
      best = std::max(best, closed);
    }
    INFO("PP from " << key.phoneme << " at " << key.start_ms << " ms, " << key.end_ms - key.start_ms << " ms long");
    CHECK(best >= 2);
  }
  CHECK(bilabials >= 10);
}

TEST_CASE("the jaw opens on open vowels and rests when the sentence is over") {
  const Spoken s = speak("Father, are you calm? Ah, what a large car.");
  const int jaw = channel("jaw_open");
  int open_vowels = 0;
  for (const auto& key : s.timeline.keys) {
    if (key.viseme != Viseme::kAA || key.weight < 1.0f || key.end_ms - key.start_ms < 80.0) continue;
    ++open_vowels;
    const Nanos from = s.anchor + static_cast<Nanos>(key.start_ms * 1e6) - s.lead;
    const Nanos to = s.anchor + static_cast<Nanos>(key.end_ms * 1e6) - s.lead;
    float peak = 0.0f;
    for (const auto& f : s.rec.frames) {
      if (f.stamp >= from && f.stamp <= to) peak = std::max(peak, f.values[static_cast<std::size_t>(jaw)]);
    }
    INFO(key.phoneme << " at " << key.start_ms);
    CHECK(peak >= 0.45f);
  }
  CHECK(open_vowels >= 4);
  const auto* finished = find_event(s.rec, SpeechState::kFinished);
  REQUIRE(finished);
  for (const auto& f : s.rec.frames) {
    if (f.stamp >= finished->stamp + millis(250)) CHECK(f.values[static_cast<std::size_t>(jaw)] <= 0.01f);
  }
}
