#include <catch2/catch.hpp>

#include "test_audio.h"

using namespace nadine;
using namespace nadine::asr;

TEST_CASE("one face or no direction: the utterance goes to the active user", "[attribution]") {
  SpeakerAttribution a(AttributionConfig{});
  CHECK(a.attribute(std::nullopt, 0).reason == "nobody");
  a.on_user_state("u7", true, true);
  CHECK(a.attribute(10.0, 0).user_id == "u7");
  a.on_faces({{"u3", -20, false}}, 0);
  CHECK(a.attribute(std::nullopt, 0).user_id == "u7");  // the agent's active user wins over a lone face
  a.on_user_state("u7", false, false);
  CHECK(a.attribute(std::nullopt, 0).user_id == "u3");
  CHECK(a.attribute(std::nullopt, 0).reason == "single face");
}

TEST_CASE("several faces: the face whose bearing matches the voice", "[attribution]") {
  SpeakerAttribution a(AttributionConfig{});
  a.on_faces({{"alice", -30, true}, {"bob", 25, false}}, 0);
  CHECK(a.attribute(20.0, 0).user_id == "bob");
  CHECK(a.attribute(-38.0, 0).user_id == "alice");
  // No face within 15 degrees of the voice: someone out of view.
  const Attribution unseen = a.attribute(70.0, 0);
  CHECK(unseen.user_id.empty());
  CHECK(unseen.reason == "unseen speaker");
  // Without a direction the active face is the best guess.
  CHECK(a.attribute(std::nullopt, 0).user_id == "alice");
}

TEST_CASE("old faces are forgotten", "[attribution]") {
  AttributionConfig c;
  c.faces_timeout_ms = 1000;
  SpeakerAttribution a(c);
  a.on_faces({{"alice", -30, true}, {"bob", 25, false}}, 0);
  CHECK(a.attribute(25.0, millis(900)).user_id == "bob");
  CHECK(a.attribute(25.0, millis(1100)).reason == "nobody");
}

TEST_CASE("the pipeline attributes a stereo utterance to the face at its bearing", "[attribution][pipeline]") {
  // Coherent noise with the right channel delayed: a voice from the robot's left, at asin(c*tau/d).
  AsrConfig c;
  c.partial_interval_ms = 0;
  c.attribution.faces_timeout_ms = 10000;
  AsrPipeline p(c, std::make_unique<test::RecordingBackend>("hi"), std::make_unique<EnergyVad>(c.energy, 16000), "at");
  std::mt19937 rng(4);
  std::normal_distribution<double> g(0.0, 3000.0);
  const int lag = 7;  // samples at 16 kHz, d = 0.2 m: asin(7 / 9.33) = 48.6 degrees
  std::vector<std::int16_t> mono(16000 * 3, 0);
  for (std::size_t i = 8000; i < 24000; ++i) mono[i] = static_cast<std::int16_t>(g(rng));
  audio::PcmAudio stereo;
  stereo.format = {16000, 2};
  for (std::size_t i = 0; i < mono.size(); ++i) {
    stereo.samples.push_back(mono[i]);
    stereo.samples.push_back(i >= lag ? mono[i - lag] : 0);
  }
  p.on_faces({{"alice", -40, true}, {"bob", 45, false}});
  const auto run = test::play(p, stereo);
  REQUIRE(run.finals.size() == 1);
  REQUIRE(run.finals[0].direction_deg.has_value());
  CHECK(*run.finals[0].direction_deg == Approx(48.6).margin(5));
  CHECK(run.finals[0].user_id == "bob");
}

TEST_CASE("typed text becomes a final utterance for the active user", "[attribution][pipeline]") {
  AsrConfig c;
  AsrPipeline p(c, make_text_backend(), std::make_unique<EnergyVad>(c.energy, 16000), "typed");
  p.on_user_state("u1", true, true);
  auto events = p.on_typed_text("  hello robot \n");
  REQUIRE(events.size() == 1);
  const auto& u = std::get<UtteranceEvent>(events[0]);
  CHECK(u.text == "hello robot");
  CHECK(u.user_id == "u1");
  CHECK(u.confidence == 1.0);
  CHECK(u.is_final);
  CHECK(p.on_typed_text("   ").empty());
  CHECK(std::get<UtteranceEvent>(p.on_typed_text("hi", "u9")[0]).user_id == "u9");
}
