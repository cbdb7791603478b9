#pragma once
// Phoneme -> viseme mapping (expression.md §3) and the viseme timeline built from espeak-ng's
// phoneme events. Targets are the Meta/Oculus 15 visemes; every key also carries the Microsoft
// SAPI viseme id for consumers that speak that set.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace nadine::animation {

enum class Viseme : std::uint8_t { kSil, kPP, kFF, kTH, kDD, kKK, kCH, kSS, kNN, kRR, kAA, kE, kIH, kOH, kOU };
constexpr int kVisemeCount = 15;

const char* viseme_name(Viseme v);                       // "sil", "PP", ... (Meta names)
std::optional<Viseme> viseme_from_name(std::string_view name);

// One target of a phoneme: the viseme, its share of the phoneme's duration, its strength.
struct VisemeTarget {
  Viseme viseme = Viseme::kSil;
  float fraction = 1.0f;  // diphthongs split their duration (60/40, 40/30/30)
  float weight = 1.0f;    // 0.5 for schwa and h: half way from rest to the pose
  int sapi_id = 0;
};

enum class PhonemeRule : std::uint8_t {
  kTargets,        // use `targets`
  kNextVowelHalf,  // h: the next vowel's first viseme at weight 0.5
  kHoldPrevious,   // glottal stop: keep the previous viseme (sil if none)
};

struct PhonemeMapping {
  PhonemeRule rule = PhonemeRule::kTargets;
  std::vector<VisemeTarget> targets;
  bool vowel = false;
  int sapi_id = 0;  // for the rules without targets
};

// Looks a phoneme name up: the espeak-ng mnemonic, then the mnemonic without trailing modifiers
// (# : - ; digits), then the IPA name. nullopt when nothing matches.
std::optional<PhonemeMapping> map_phoneme(std::string_view name);

// A phoneme as espeak-ng reported it: name and start in ms from the first audio sample.
struct PhonemeEvent {
  std::string name;
  double start_ms = 0.0;
};

struct VisemeKey {
  double start_ms = 0.0;
  double end_ms = 0.0;
  Viseme viseme = Viseme::kSil;
  float weight = 1.0f;
  int sapi_id = 0;
  std::string phoneme;  // the source phoneme, for logs and tests
};

struct VisemeTimeline {
  std::vector<VisemeKey> keys;              // ordered, contiguous, consecutive keys may repeat a viseme
  std::vector<std::string> unknown_phonemes;  // names that fell through the table (held previous)
  double duration_ms = 0.0;

  // The key active at `t_ms` (nullptr before the first or after the last).
  const VisemeKey* at(double t_ms) const;
  // Index of the key active at t_ms, starting the search at `hint` (a cursor for monotonic time).
  int index_at(double t_ms, int hint = 0) const;
};

// Builds the timeline. Each phoneme lasts until the next one; the last until `total_ms`.
// Unknown names hold the previous viseme and are logged once per process.
VisemeTimeline build_viseme_timeline(const std::vector<PhonemeEvent>& phonemes, double total_ms);

}  // namespace nadine::animation
