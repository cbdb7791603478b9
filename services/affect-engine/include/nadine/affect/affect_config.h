#pragma once
// Configuration of the affect engine: every model constant of specs/affect-model.md §11, the
// personality, contagion and the service's publishing rate. Defaults are the spec's defaults.
#include <array>
#include <cstdint>
#include <string>

#include "nadine/affect/affect_types.h"
#include "nadine/common/config.h"

namespace nadine::affect {

enum class NeuroticismMode { kStability, kAlmaLiteral };
enum class ModulationMode { kAlmaCongruent, kAlma, kCongruence, kNone };
enum class PullMode { kGeometric, kAlmaLiteral };
enum class PadTable { kEkmanRm77, kAlmaOcc };
enum class DecayFn { kLinear, kExponential, kTanh };

const char* to_string(NeuroticismMode mode);
const char* to_string(ModulationMode mode);
const char* to_string(PullMode mode);
const char* to_string(PadTable table);
const char* to_string(DecayFn fn);

// The model's constants, named as the spec's config keys.
struct ModelSettings {
  std::string profile = "default";  // "default" or "alma_compat" (sets the next three defaults)
  NeuroticismMode neuroticism_mode = NeuroticismMode::kStability;
  ModulationMode modulation = ModulationMode::kAlmaCongruent;
  PullMode pull_mode = PullMode::kGeometric;
  PadTable pad_table = PadTable::kEkmanRm77;
  DecayFn decay_fn = DecayFn::kLinear;
  double kappa = 0.2;                     // emotion influence of a trait
  double max_baseline = 0.5;              // cap of a personality baseline b_e
  std::int64_t emotion_decay_ms = 20000;  // life of a full-range (R = 1) linear emotion
  std::int64_t tick_ms = 500;             // period of the mood and decay tick
  double tanh_character = 0.2;            // tanh decay shape
  double exp_end_ratio = 0.004;           // exponential decay: R fraction left at call xEnd
  std::int64_t mood_return_ms = 600000;   // T, the return time to the default mood
  int mood_steps = 100;                   // S
  double default_mood_impact = 0.25;
  std::int64_t return_ref_ms = 1800000;
  double snap_default = 0.006;  // return: snap to M0 when every |M0_i - M_i| is below
  double snap_center = 0.001;   // emotion phase: snap to EC when every |EC_i - M_i| is below
  double lowest = 1e-4;         // a step direction with every |d_i| <= lowest is undefined
  double eps_active = 1e-9;     // an entry is active iff I - b > eps_active
  double theta_p = 0.25;        // congruence mode: weight of the default mood
  double theta_m = 0.25;        // congruence mode: weight of the current mood
  double theta_c = 0.3;         // alma_congruent mode: weight of the congruence term
  std::array<double, 3> congruence_weights = {1.0, 0.3, 0.3};  // alma_congruent, over (P, A, D)

  // Derived.
  int decay_calls() const { return static_cast<int>(emotion_decay_ms / tick_ms); }  // n
  double return_factor() const {                                                    // c of §8
    return default_mood_impact * (static_cast<double>(return_ref_ms) / static_cast<double>(mood_return_ms)) /
           static_cast<double>(mood_steps);
  }
};

// Emotional contagion from the user's perceived emotion (design choice, off by default): a
// perceived non-neutral emotion becomes an event of intensity gain * confidence, caused by that user.
struct ContagionSettings {
  bool enabled = false;
  double gain = 0.3;                    // stored I_raw = gain * perceived confidence
  double min_confidence = 0.5;          // perceived emotions below this are ignored
  std::int64_t min_interval_ms = 5000;  // at most one contagion event per interval (pitfall 2)
};

struct AffectConfig {
  Personality personality{0.4, 0.3, 0.6, 0.5, -0.2};  // as given, converted to [-1, 1]
  PersonalityScale personality_scale = PersonalityScale::kOcean;
  ModelSettings model;
  ContagionSettings contagion;
  std::int64_t publish_period_ms = 500;  // affect/state is also republished at this period (2 Hz)
  // Where the service keeps its state between runs ("" = nowhere); relative to the robot's data_dir.
  std::string state_file;
};

// Reads the model keys of §11 from `node` (the `affect:` section, or a simulator script's
// `settings:`), starting from `settings`. Checks ranges and the cross-key rules; does not call
// finish(), so callers may read more keys from the same node. Throws nadine::ConfigError.
void read_model_settings(ConfigNode& node, ModelSettings& settings);
// Cross-key rules (emotion_decay_ms a multiple of tick_ms, c < 1); errors name the key at `node`.
void check_model_settings(const ConfigNode& node, const ModelSettings& settings);
// Reads {O, C, E, A, N} (each optional, default from `fallback`) on `scale`, returns [-1, 1] traits.
Personality read_personality(ConfigNode node, PersonalityScale scale, const Personality& fallback);
// Reads the whole `affect:` section and calls finish() on it and its children.
AffectConfig read_affect_config(ConfigNode node);

// A short canonical text of every model setting, and a stable 64-bit FNV-1a hash of it (hex), so a
// published state names the exact model that produced it.
std::string describe(const ModelSettings& settings);
std::string settings_hash(const ModelSettings& settings);

}  // namespace nadine::affect
