#include <catch2/catch.hpp>

#include "nadine/animation/speech_synthesizer.h"
#include "nadine/animation/viseme.h"

using namespace nadine::animation;

namespace {

// Every mnemonic of the expression.md §3 table with the viseme of its first target.
const std::vector<std::pair<std::string, std::string>> kTableRows = {
    {"_", "sil"}, {"_:", "sil"}, {";", "sil"}, {"p", "PP"}, {"b", "PP"}, {"m", "PP"}, {"f", "FF"}, {"v", "FF"},
    {"T", "TH"}, {"D", "TH"}, {"t", "DD"}, {"d", "DD"}, {"t2", "DD"}, {"t#", "DD"}, {"n", "nn"}, {"n-", "nn"},
    {"l", "nn"}, {"@L", "nn"}, {"k", "kk"}, {"g", "kk"}, {"N", "kk"}, {"tS", "CH"}, {"dZ", "CH"}, {"S", "CH"},
    {"Z", "CH"}, {"s", "SS"}, {"z", "SS"}, {"r", "RR"}, {"r-", "RR"}, {"w", "ou"}, {"j", "ih"}, {"i:", "ih"},
    {"i", "ih"}, {"I", "ih"}, {"I2", "ih"}, {"I#", "ih"}, {"E", "E"}, {"a", "aa"}, {"aa", "aa"}, {"a#", "aa"},
    {"V", "aa"}, {"@", "aa"}, {"@2", "aa"}, {"A:", "aa"}, {"0", "aa"}, {"3", "RR"}, {"3:", "RR"}, {"O2", "oh"},
    {"O:", "oh"}, {"oU", "oh"}, {"U", "ou"}, {"u:", "ou"}, {"aI", "aa"}, {"aI3", "aa"}, {"aU", "aa"}, {"eI", "E"},
    {"OI", "oh"}, {"i@", "ih"}, {"e@", "E"}, {"A@", "aa"}, {"O@", "oh"}, {"o@", "oh"}, {"U@", "ou"}, {"i@3", "ih"}};

// The Rainbow Passage (Fairbanks 1960), first paragraph: phonetically rich English.
const char* kRainbowPassage =
    "When the sunlight strikes raindrops in the air, they act as a prism and form a rainbow. The rainbow is "
    "a division of white light into many beautiful colors. These take the shape of a long round arch, with "
    "its path high above, and its two ends apparently beyond the horizon. There is, according to legend, a "
    "boiling pot of gold at one end. People look, but no one ever finds it. When a man looks for something "
    "beyond his reach, his friends say he is looking for the pot of gold at the end of the rainbow.";

// Wells lexical-set keywords: every English vowel class.
const char* kWellsWords =
    "kit dress trap lot strut foot bath cloth nurse fleece face palm thought goat goose price choice mouth "
    "near square start north force cure happy letter comma fire hour player loyal mirror tour";

}  // namespace

TEST_CASE("every row of the phoneme table maps without a fallback") {
  for (const auto& [mnemonic, viseme] : kTableRows) {
    INFO(mnemonic);
    const auto m = map_phoneme(mnemonic);
    REQUIRE(m.has_value());
    REQUIRE(m->rule == PhonemeRule::kTargets);
    CHECK(std::string(viseme_name(m->targets.front().viseme)) == viseme);
  }
  CHECK(map_phoneme("h")->rule == PhonemeRule::kNextVowelHalf);
  CHECK(map_phoneme("?")->rule == PhonemeRule::kHoldPrevious);
}

TEST_CASE("diphthongs split their duration and carry SAPI ids") {
  const auto ai = map_phoneme("aI3");
  REQUIRE(ai->targets.size() == 3);
  CHECK(ai->targets[0].fraction == Approx(0.4));
  CHECK(ai->targets[2].viseme == Viseme::kRR);
  CHECK(ai->targets[2].sapi_id == 13);
  auto timeline = build_viseme_timeline({{"eI", 100.0}, {"_", 200.0}}, 300.0);
  REQUIRE(timeline.keys.size() == 3);
  CHECK(timeline.keys[0].viseme == Viseme::kE);
  CHECK(timeline.keys[0].end_ms == Approx(160.0));
  CHECK(timeline.keys[1].viseme == Viseme::kIH);
  CHECK(timeline.keys[1].end_ms == Approx(200.0));
  CHECK(timeline.keys[1].sapi_id == 4);
  CHECK(timeline.keys[2].end_ms == Approx(300.0));
}

TEST_CASE("h takes the next vowel's viseme at half weight and a glottal stop holds") {
  auto timeline = build_viseme_timeline({{"h", 0.0}, {"@", 50.0}, {"?", 100.0}, {"oU", 150.0}}, 250.0);
  REQUIRE(timeline.keys.size() == 5);
  CHECK(timeline.keys[0].viseme == Viseme::kAA);
  CHECK(timeline.keys[0].weight == Approx(0.5));
  CHECK(timeline.keys[1].weight == Approx(0.5));  // schwa is aa at 0.5
  CHECK(timeline.keys[2].viseme == Viseme::kAA);  // ? holds the schwa
  CHECK(timeline.keys[3].viseme == Viseme::kOH);
  CHECK(timeline.keys[4].viseme == Viseme::kOU);
  CHECK(timeline.unknown_phonemes.empty());
}

TEST_CASE("unknown phonemes fall back: modifiers stripped, IPA names, else hold the previous") {
  CHECK(map_phoneme("E2")->targets.front().viseme == Viseme::kE);   // stripped digit
  CHECK(map_phoneme("u:#")->targets.front().viseme == Viseme::kOU); // stripped #
  CHECK(map_phoneme("ə")->targets.front().viseme == Viseme::kAA);   // IPA
  CHECK(map_phoneme("ˈaɪ")->targets.front().viseme == Viseme::kAA); // IPA with a stress mark
  CHECK_FALSE(map_phoneme("Q!").has_value());
  auto timeline = build_viseme_timeline({{"m", 0.0}, {"Q!", 40.0}}, 100.0);
  REQUIRE(timeline.keys.size() == 2);
  CHECK(timeline.keys[1].viseme == Viseme::kPP);
  REQUIRE(timeline.unknown_phonemes == std::vector<std::string>{"Q!"});
}

TEST_CASE("espeak-ng's phonemes for the Rainbow Passage and the Wells words all fall in the table") {
  auto synth = EspeakSynthesizer::create();
  REQUIRE(synth);
  for (const char* text : {kRainbowPassage, kWellsWords}) {
    auto speech = (*synth)->synthesize(text, Prosody{}, false);
    REQUIRE(speech);
    REQUIRE(speech->phonemes.size() > 50);
    auto timeline = build_viseme_timeline(speech->phonemes, speech->duration_ms());
    CHECK(timeline.unknown_phonemes.empty());
    for (const auto& name : timeline.unknown_phonemes) WARN("unknown phoneme " << name);
  }
}

TEST_CASE("the timeline is contiguous and index_at finds keys from any hint") {
  auto timeline = build_viseme_timeline({{"_", 0}, {"h", 11}, {"@", 62}, {"l", 112}, {"oU", 219}, {"_:", 439}}, 589);
  for (std::size_t i = 1; i < timeline.keys.size(); ++i) CHECK(timeline.keys[i].start_ms == Approx(timeline.keys[i - 1].end_ms));
  CHECK(timeline.at(-1.0) == nullptr);
  CHECK(timeline.at(589.0) == nullptr);
  CHECK(timeline.at(120.0)->viseme == Viseme::kNN);
  CHECK(timeline.index_at(5.0, 4) == 0);
}
