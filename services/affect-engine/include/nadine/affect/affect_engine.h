#pragma once
// AffectEngine: personality, mood and emotions in time (specs/affect-model.md §10). Time is the
// integer millisecond count since engine start, passed in by the caller; the engine never reads a
// clock and uses no randomness, so the same events give bit-identical snapshots.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "nadine/affect/affect_config.h"
#include "nadine/affect/affect_types.h"
#include "nadine/common/result.h"

namespace nadine::affect {

// One stored emotion (§5): each event gets its own entry; entries never merge.
struct EmotionEntry {
  EmotionLabel label = EmotionLabel::kNeutral;
  double initial = 0.0;    // I0
  double baseline = 0.0;   // b
  double intensity = 0.0;  // I_k after `calls` decay calls
  int x_end = 0;           // xEnd
  int calls = 0;           // k
  std::string cause;
  bool operator==(const EmotionEntry&) const = default;
};

enum class MoodPhase { kEmotion, kReturning, kAtDefault };
const char* to_string(MoodPhase phase);

struct ActiveEmotion {
  EmotionLabel label = EmotionLabel::kNeutral;
  double intensity = 0.0;
  bool operator==(const ActiveEmotion&) const = default;
};

struct LastAppraisal {
  bool present = false;
  std::int64_t t_ms = 0;
  EmotionLabel label = EmotionLabel::kNeutral;
  double raw_intensity = 0.0;
  double stored_intensity = 0.0;
  std::string cause;
  bool operator==(const LastAppraisal&) const = default;
};

// What §14 asks to expose.
struct AffectSnapshot {
  std::int64_t t_ms = 0;
  // Dominant active emotion; neutral, 0 and (0,0,0) when none is active.
  EmotionLabel emotion = EmotionLabel::kNeutral;
  double emotion_intensity = 0.0;
  double emotion_baseline = 0.0;
  std::string emotion_cause;
  Pad emotion_pad{0.0, 0.0, 0.0};     // the emotion centre EC
  double emotion_weight = 0.0;        // W
  std::vector<ActiveEmotion> active;  // every active label, alphabetical
  // Mood.
  Pad mood{0.0, 0.0, 0.0};
  std::string mood_octant;
  std::string mood_strength;
  std::string mood_display;
  double mood_norm = 0.0;
  MoodPhase phase = MoodPhase::kAtDefault;
  // Personality and default mood.
  Personality personality;
  NeuroticismMode neuroticism_mode = NeuroticismMode::kStability;
  Pad default_mood{0.0, 0.0, 0.0};
  std::string default_mood_display;
  LastAppraisal last_appraisal;
  std::string profile;
  std::string settings_hash;
  bool operator==(const AffectSnapshot&) const = default;
};

// Everything needed to continue after a restart (§10: mood, default mood, every entry with its
// decay counter, and the next tick time).
struct EngineState {
  std::int64_t now_ms = 0;
  std::int64_t next_tick_ms = 0;
  Personality personality;
  Pad mood{0.0, 0.0, 0.0};
  Pad default_mood{0.0, 0.0, 0.0};
  std::vector<EmotionEntry> entries;
  LastAppraisal last_appraisal;
  bool operator==(const EngineState&) const = default;
};

class AffectEngine {
 public:
  // Settings and personality must be valid (read_affect_config checks them); see validate().
  AffectEngine(const ModelSettings& settings, const Personality& personality);
  // Checks the invariants the equations need; the config reader enforces the same with key names.
  static Status validate(const ModelSettings& settings, const Personality& personality);

  std::int64_t now_ms() const { return now_ms_; }
  std::int64_t next_tick_ms() const { return next_tick_ms_; }

  // Runs the next tick (at next_tick_ms()) and moves the time there.
  void run_next_tick();
  // Runs every tick with t_k <= t_ms, in order; the time becomes max(now, t_ms). Returns the count.
  int advance_to(std::int64_t t_ms);

  // An appraisal at time t_ms (late stamps are applied now). Returns the stored intensity I0,
  // or clamp01(I_raw) for neutral. NaN intensities are rejected.
  Result<double> on_emotion(std::int64_t t_ms, EmotionLabel label, double raw_intensity,
                            std::string_view cause);
  // Same with a label name; unknown names are rejected.
  Result<double> on_emotion(std::int64_t t_ms, std::string_view label, double raw_intensity,
                            std::string_view cause);

  // New personality: M0 and M jump to the new default mood, every entry is dropped (ALMA).
  void set_personality(const Personality& personality);

  const Pad& mood() const { return mood_; }
  const Pad& default_mood() const { return default_mood_; }
  const Personality& personality() const { return personality_; }
  const ModelSettings& settings() const { return settings_; }
  const std::vector<EmotionEntry>& entries() const { return entries_; }
  int ticks_run() const { return ticks_run_; }

  // Current intensity of a label: the maximum over its active entries, 0 if none is active.
  double label_intensity(EmotionLabel label) const;
  AffectSnapshot snapshot() const;

  EngineState save_state() const;
  // Rejects a state whose PAD points or intensities are out of range.
  Status restore_state(const EngineState& state);

 private:
  bool active(const EmotionEntry& entry) const {
    return entry.intensity - entry.baseline > settings_.eps_active;
  }
  // Per-label maxima over active entries, W and EC. Returns false when no emotion phase applies.
  bool emotion_centre(std::array<double, kEmotionCount>& maxima, double& weight, Pad& centre) const;
  void tick();

  ModelSettings settings_;
  std::string settings_hash_;
  Personality personality_;
  Pad default_mood_{0.0, 0.0, 0.0};
  Pad mood_{0.0, 0.0, 0.0};
  std::vector<EmotionEntry> entries_;
  std::int64_t now_ms_ = 0;
  std::int64_t next_tick_ms_ = 0;
  int ticks_run_ = 0;
  LastAppraisal last_appraisal_;
};

}  // namespace nadine::affect
