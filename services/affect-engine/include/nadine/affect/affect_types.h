#pragma once
// Basic vocabulary of the affect model (specs/affect-model.md §1): PAD points, OCEAN personality,
// the appraisal labels and the mood words.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace nadine::affect {

// A point in Pleasure-Arousal-Dominance space, each axis in [-1, 1].
using Pad = std::array<double, 3>;
constexpr int kP = 0;
constexpr int kA = 1;
constexpr int kD = 2;

// Big-Five traits, each in [-1, 1], 0 = average. `n` is neuroticism (not stability).
struct Personality {
  double o = 0.0;
  double c = 0.0;
  double e = 0.0;
  double a = 0.0;
  double n = 0.0;

  std::array<double, 5> as_array() const { return {o, c, e, a, n}; }
  bool operator==(const Personality&) const = default;
};

// How questionnaire scores are given (design choice of the spec, §1).
enum class PersonalityScale {
  kOcean,    // already in [-1, 1]
  kUnit,     // [0, 1]:  t = 2s - 1
  kLikert5,  // [1, 5]:  t = (s - 3) / 2
};
const char* to_string(PersonalityScale scale);
std::optional<PersonalityScale> parse_personality_scale(std::string_view text);
// Converts one questionnaire score to a trait in [-1, 1]; the caller has range-checked it.
double trait_from_score(double score, PersonalityScale scale);

// The appraisal labels. The six emotions are numbered in alphabetical order, the order every sum
// over labels runs in (§1), so results are bit-reproducible. Neutral is last and never stored.
enum class EmotionLabel : std::uint8_t {
  kAnger = 0,
  kDisgust = 1,
  kFear = 2,
  kHappiness = 3,
  kSadness = 4,
  kSurprise = 5,
  kNeutral = 6,
};
constexpr int kEmotionCount = 6;  // without neutral

const char* to_string(EmotionLabel label);
std::optional<EmotionLabel> parse_emotion_label(std::string_view text);
constexpr int index_of(EmotionLabel label) {
  return static_cast<int>(label);
}
constexpr EmotionLabel label_at(int index) {
  return static_cast<EmotionLabel>(index);
}

// Dominance tie order of §14: happiness, sadness, anger, fear, disgust, surprise.
constexpr std::array<EmotionLabel, kEmotionCount> kDominanceOrder = {
    EmotionLabel::kHappiness, EmotionLabel::kSadness, EmotionLabel::kAnger,
    EmotionLabel::kFear,      EmotionLabel::kDisgust, EmotionLabel::kSurprise};

// Mood words (§9, ALMA Mood.getMoodWord / getMoodWordIntensity).
std::string_view octant_name(const Pad& mood);     // "Exuberant" ... or "Neutral" at the origin
std::string_view intensity_word(const Pad& mood);  // "neutral", "slightly", "moderate", "fully"
std::string display_label(const Pad& mood);        // "moderate Exuberant"; "Neutral" at the origin
double norm(const Pad& v);

}  // namespace nadine::affect
