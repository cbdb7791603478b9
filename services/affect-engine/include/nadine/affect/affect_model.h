#pragma once
// The stateless equations of specs/affect-model.md §2–§8. AffectEngine strings them together in
// time; they are public so tests and tools can check each step on its own.
#include <array>
#include <optional>

#include "nadine/affect/affect_config.h"
#include "nadine/affect/affect_types.h"

namespace nadine::affect {

double clamp1(double x);   // clamp to [-1, 1]
double clamp01(double x);  // clamp to [0, 1]
Pad clamp(const Pad& v);

// §2: Mehrabian's Big-Five -> PAD regressions, with the chosen sign of neuroticism.
Pad default_mood(const Personality& traits, NeuroticismMode mode);

// §3: the PAD vector of a label in a table; neutral has none (returns (0,0,0)).
const Pad& emotion_pad(EmotionLabel label, PadTable table);

// §4: trait-sign vector sigma(e) over (O, C, E, A, N).
const std::array<int, 5>& trait_signs(EmotionLabel label);
// PI(T, e) = kappa * sum_j T_j sigma_j(e)
double personality_influence(const Personality& traits, EmotionLabel label, double kappa);
// b(T, e) = min(max(PI, 0), max_baseline)
double personality_baseline(const Personality& traits, EmotionLabel label, const ModelSettings& s);
// Temporary traits read from the mood's dominant axis (all zero without a strictly dominant axis).
Personality moody_traits(const Pad& mood, NeuroticismMode mode);
// The modulated intensity I_mod (before the storage floor max(I_mod, b_e)).
double modulate(double raw_intensity, EmotionLabel label, const Pad& mood, const Pad& default_mood,
                const Personality& traits, const ModelSettings& s);

// §5: intensity after decay call k of an entry with start I0 and baseline b.
int decay_end_call(double initial, double baseline, const ModelSettings& s);  // xEnd
double decayed_intensity(double initial, double baseline, int x_end, int call, const ModelSettings& s);

// §7: the step vector dir(EC, X0); nullopt when every |d_i| <= lowest (the mood does not move).
std::optional<Pad> step_direction(const Pad& center, const Pad& origin, const ModelSettings& s);
bool in_octant(const Pad& center, const Pad& mood);
bool beyond(const Pad& center, const Pad& mood);
// move(M, s, v, lock): one mood step of weight `weight`.
Pad move_mood(const Pad& mood, double weight, const Pad& direction, bool lock, int mood_steps);
// One emotion-phase update of the mood toward/away from the emotion centre with weight W.
Pad emotion_phase_step(const Pad& mood, const Pad& center, double weight, const ModelSettings& s);
// §8: one return step toward the default mood.
Pad return_step(const Pad& mood, const Pad& default_mood, const ModelSettings& s);

}  // namespace nadine::affect
