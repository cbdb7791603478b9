#include <catch2/catch.hpp>

#include "nadine/animation/speech_synthesizer.h"

using namespace nadine::animation;

namespace {
std::unique_ptr<EspeakSynthesizer> synth() {
  auto s = EspeakSynthesizer::create();
  if (!s) FAIL(s.error().describe());
  return std::move(s).value();
}
}  // namespace

TEST_CASE("espeak-ng reproduces the spec's worked example within 1 ms") {
  // expression.md §2.2: en-us, SSML with one mark.
  const std::vector<std::pair<std::string, double>> expected = {
      {"h", 11},   {"@", 62},  {"l", 112}, {"oU", 219}, {"_:", 439}, {"_", 589},  {"aI", 589}, {"a#", 664},
      {"m", 723},  {"n", 789}, {"eI", 850}, {"d", 900},  {"i:", 987}, {"n", 1172}, {"_:", 1285}};
  auto s = synth();
  auto speech = s->synthesize("<speak>Hello, <mark name=\"g1\"/>I am Nadine.</speak>", Prosody{}, true);
  REQUIRE(speech);
  CHECK(speech->sample_rate == 22050);
  REQUIRE(speech->phonemes.size() >= expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    INFO("phoneme " << i);
    CHECK(speech->phonemes[i].name == expected[i].first);
    CHECK(speech->phonemes[i].start_ms == Approx(expected[i].second).margin(1.0));
  }
  REQUIRE(speech->marks.size() == 1);
  CHECK(speech->marks[0].name == "g1");
  CHECK(speech->marks[0].start_ms == Approx(589).margin(1.0));
  CHECK(speech->words.size() == 3);  // WORD 0, 589, 789 as in the spec's stream
  CHECK(speech->duration_ms() > 1285.0);
}

TEST_CASE("a slower rate gives longer speech with the same phonemes") {
  auto s = synth();
  Prosody fast, slow;
  slow.rate_wpm = 120;
  auto a = s->synthesize("Nice to meet you, Peter.", fast, false);
  auto b = s->synthesize("Nice to meet you, Peter.", slow, false);
  REQUIRE(a);
  REQUIRE(b);
  CHECK(b->duration_ms() > a->duration_ms() * 1.2);
  REQUIRE(a->phonemes.size() == b->phonemes.size());
  for (std::size_t i = 0; i < a->phonemes.size(); ++i) CHECK(a->phonemes[i].name == b->phonemes[i].name);
}

TEST_CASE("plain text with markup characters is spoken literally, not parsed") {
  auto s = synth();
  auto speech = s->synthesize("3 < 4 & 5 > 2", Prosody{}, false);
  REQUIRE(speech);
  CHECK(speech->pcm.size() > 1000);
}

TEST_CASE("an unknown voice is an error, not a crash") {
  auto s = synth();
  Prosody p;
  p.voice = "no-such-voice-xx";
  auto speech = s->synthesize("hello", p, false);
  REQUIRE_FALSE(speech);
  CHECK(speech.error().code == nadine::ErrorCode::kInvalidArgument);
  // The engine keeps working with a good voice afterwards.
  CHECK(s->synthesize("hello", Prosody{}, false));
}
