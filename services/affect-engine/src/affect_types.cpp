#include "nadine/affect/affect_types.h"

#include <cmath>

namespace nadine::affect {

const char* to_string(PersonalityScale scale) {
  switch (scale) {
    case PersonalityScale::kOcean: return "ocean";
    case PersonalityScale::kUnit: return "unit";
    case PersonalityScale::kLikert5: return "likert5";
  }
  return "?";
}

std::optional<PersonalityScale> parse_personality_scale(std::string_view text) {
  if (text == "ocean") return PersonalityScale::kOcean;
  if (text == "unit") return PersonalityScale::kUnit;
  if (text == "likert5") return PersonalityScale::kLikert5;
  return std::nullopt;
}

double trait_from_score(double score, PersonalityScale scale) {
  switch (scale) {
    case PersonalityScale::kOcean: return score;
    case PersonalityScale::kUnit: return 2.0 * score - 1.0;
    case PersonalityScale::kLikert5: return (score - 3.0) / 2.0;
  }
  return score;
}

const char* to_string(EmotionLabel label) {
  switch (label) {
    case EmotionLabel::kAnger: return "anger";
    case EmotionLabel::kDisgust: return "disgust";
    case EmotionLabel::kFear: return "fear";
    case EmotionLabel::kHappiness: return "happiness";
    case EmotionLabel::kSadness: return "sadness";
    case EmotionLabel::kSurprise: return "surprise";
    case EmotionLabel::kNeutral: return "neutral";
  }
  return "?";
}

std::optional<EmotionLabel> parse_emotion_label(std::string_view text) {
  for (int i = 0; i <= kEmotionCount; ++i) {
    if (text == to_string(label_at(i))) return label_at(i);
  }
  return std::nullopt;
}

double norm(const Pad& v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

std::string_view octant_name(const Pad& mood) {
  if (mood[kP] == 0.0 && mood[kA] == 0.0 && mood[kD] == 0.0) return "Neutral";
  // Zero counts as positive (§9).
  const int index = 4 * (mood[kP] < 0.0) + 2 * (mood[kA] < 0.0) + (mood[kD] < 0.0);
  static constexpr std::string_view kNames[8] = {"Exuberant", "Dependent", "Relaxed",    "Docile",
                                                 "Hostile",   "Anxious",   "Disdainful", "Bored"};
  return kNames[index];
}

std::string_view intensity_word(const Pad& mood) {
  const double length = norm(mood);
  if (length == 0.0) return "neutral";
  if (length <= 0.5) return "slightly";
  if (length <= 1.0) return "moderate";
  return "fully";
}

std::string display_label(const Pad& mood) {
  if (norm(mood) == 0.0) return "Neutral";
  return std::string(intensity_word(mood)) + " " + std::string(octant_name(mood));
}

}  // namespace nadine::affect
