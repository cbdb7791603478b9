#include "nadine/affect/affect_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace nadine::affect {
namespace {

int sign(double x) {
  return (x > 0.0) - (x < 0.0);
}  // sgn(0) = 0

double dot(const Pad& a, const Pad& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

Pad unit(const Pad& v) {
  const double length = norm(v);
  return {v[0] / length, v[1] / length, v[2] / length};
}

// §3, indexed by EmotionLabel (alphabetical); neutral last with no vector.
constexpr std::array<Pad, kEmotionCount + 1> kEkmanRm77 = {{
    {-0.51, 0.59, 0.25},    // anger
    {-0.60, 0.35, 0.11},    // disgust
    {-0.64, 0.60, -0.43},   // fear
    {0.76, 0.48, 0.35},     // happiness
    {-0.63, -0.27, -0.33},  // sadness
    {0.40, 0.67, -0.13},    // surprise
    {0.0, 0.0, 0.0},        // neutral
}};
constexpr std::array<Pad, kEmotionCount + 1> kAlmaOcc = {{
    {-0.51, 0.59, 0.25},    // anger (OCC Anger)
    {-0.40, 0.20, 0.10},    // disgust (Disliking)
    {-0.64, 0.60, -0.43},   // fear (Fear)
    {0.40, 0.20, 0.10},     // happiness (Joy)
    {-0.40, -0.20, -0.50},  // sadness (Distress)
    {0.40, 0.67, -0.13},    // surprise: no OCC type, the R&M vector is reused
    {0.0, 0.0, 0.0},        // neutral
}};

// §4 trait signs over (O, C, E, A, N), from ALMA PersonalityEmotionsRelations.
constexpr std::array<std::array<int, 5>, kEmotionCount + 1> kTraitSigns = {{
    {0, 0, 0, -1, 1},  // anger (Anger)
    {0, 0, 0, -1, 1},  // disgust (Disliking)
    {-1, 0, 0, 0, 1},  // fear (Fear)
    {1, 0, 1, 0, 0},   // happiness (Joy)
    {1, 0, 0, 0, 1},   // sadness (Distress)
    {0, 0, 0, 0, 0},   // surprise (no ALMA type)
    {0, 0, 0, 0, 0},   // neutral
}};

// The dominant axis of M: the one whose |value| is strictly larger than both others, or -1.
int dominant_axis(const Pad& m) {
  const double p = std::fabs(m[kP]), a = std::fabs(m[kA]), d = std::fabs(m[kD]);
  if (p > a && p > d) return kP;
  if (a > p && a > d) return kA;
  if (d > p && d > a) return kD;
  return -1;
}

double alma_modulation(double raw, EmotionLabel label, const Pad& mood, const Personality& traits,
                       const ModelSettings& s) {
  const Personality moody = moody_traits(mood, s.neuroticism_mode);
  const double i1 = raw * (1.0 + personality_influence(traits, label, s.kappa)) +
                    personality_influence(moody, label, s.kappa);
  const double floor = personality_baseline(traits, label, s) + personality_baseline(moody, label, s);
  return clamp01(std::max(std::min(i1, 1.0), floor));
}

}  // namespace

double clamp1(double x) {
  return std::min(1.0, std::max(-1.0, x));
}
double clamp01(double x) {
  return std::min(1.0, std::max(0.0, x));
}
Pad clamp(const Pad& v) {
  return {clamp1(v[0]), clamp1(v[1]), clamp1(v[2])};
}

Pad default_mood(const Personality& t, NeuroticismMode mode) {
  // Mehrabian's regressor is emotional stability S = -N (stability mode, the default).
  const double x = mode == NeuroticismMode::kStability ? -t.n : t.n;
  const double p0 = 0.21 * t.e + 0.59 * t.a + 0.19 * x;
  const double a0 = 0.15 * t.o + 0.30 * t.a - 0.57 * x;
  const double d0 = 0.25 * t.o + 0.17 * t.c + 0.60 * t.e - 0.32 * t.a;
  return {clamp1(p0), clamp1(a0), clamp1(d0)};
}

const Pad& emotion_pad(EmotionLabel label, PadTable table) {
  const auto& rows = table == PadTable::kEkmanRm77 ? kEkmanRm77 : kAlmaOcc;
  return rows[index_of(label)];
}

const std::array<int, 5>& trait_signs(EmotionLabel label) {
  return kTraitSigns[index_of(label)];
}

double personality_influence(const Personality& traits, EmotionLabel label, double kappa) {
  const std::array<double, 5> t = traits.as_array();
  const std::array<int, 5>& sigma = trait_signs(label);
  double sum = 0.0;
  for (int j = 0; j < 5; ++j) {
    if (sigma[j] != 0) sum += t[j] * sigma[j];
  }
  return kappa * sum;
}

double personality_baseline(const Personality& traits, EmotionLabel label, const ModelSettings& s) {
  return std::min(std::max(personality_influence(traits, label, s.kappa), 0.0), s.max_baseline);
}

Personality moody_traits(const Pad& m, NeuroticismMode mode) {
  Personality out;
  switch (dominant_axis(m)) {
    case kP:
      out.c = clamp1(0.25 * m[kP] + 0.19 * m[kD]);
      out.a = clamp1(0.74 * m[kP] + 0.13 * m[kA] - 0.18 * m[kD]);
      break;
    case kA: {
      const double s = 0.43 * m[kP] - 0.49 * m[kA];
      out.n = clamp1(mode == NeuroticismMode::kStability ? -s : s);
      break;
    }
    case kD:
      out.o = clamp1(0.16 * m[kP] + 0.24 * m[kA] + 0.46 * m[kD]);
      out.e = clamp1(0.29 * m[kP] + 0.59 * m[kD]);
      break;
    default: break;
  }
  return out;
}

double modulate(double raw, EmotionLabel label, const Pad& mood, const Pad& m0, const Personality& traits,
                const ModelSettings& s) {
  if (label == EmotionLabel::kNeutral) return clamp01(raw);
  switch (s.modulation) {
    case ModulationMode::kNone: return clamp01(raw);
    case ModulationMode::kAlma: return alma_modulation(raw, label, mood, traits, s);
    case ModulationMode::kCongruence: {
      const Pad e = unit(emotion_pad(label, s.pad_table));
      return clamp01(raw + s.theta_p * dot(e, m0) + s.theta_m * dot(e, mood));
    }
    case ModulationMode::kAlmaCongruent: {
      const double alma = alma_modulation(raw, label, mood, traits, s);
      const Pad e = unit(emotion_pad(label, s.pad_table));
      double c = 0.0;
      for (int i = 0; i < 3; ++i) c += s.congruence_weights[i] * e[i] * (mood[i] - m0[i]);
      return clamp01(alma + s.theta_c * c);
    }
  }
  return clamp01(raw);
}

int decay_end_call(double initial, double baseline, const ModelSettings& s) {
  const double range = initial - baseline;
  // The 1e-9 is the spec's rounding guard (§5).
  return static_cast<int>(std::floor(s.decay_calls() * range + 1e-9));
}

double decayed_intensity(double initial, double b, int x_end, int k, const ModelSettings& s) {
  const double n = s.decay_calls();
  const double range = initial - b;
  switch (s.decay_fn) {
    case DecayFn::kLinear: {
      const double value = initial - k / n;
      return (k <= x_end && value >= b) ? value : b;
    }
    case DecayFn::kExponential:
      if (k <= x_end && x_end > 0) return b + range * std::exp(k * std::log(s.exp_end_ratio) / x_end);
      return b;
    case DecayFn::kTanh:
      if (k <= x_end) {
        const double sf = 1.0 / (s.tanh_character * n);
        const double s0 = 0.5 * x_end * sf / range;
        return b + (range / 2.0) * (1.0 - std::tanh((k - 1) * sf / range - s0));
      }
      return b;
  }
  return b;
}

std::optional<Pad> step_direction(const Pad& center, const Pad& origin, const ModelSettings& s) {
  const Pad d{center[0] - origin[0], center[1] - origin[1], center[2] - origin[2]};
  if (std::fabs(d[0]) <= s.lowest && std::fabs(d[1]) <= s.lowest && std::fabs(d[2]) <= s.lowest) {
    return std::nullopt;
  }
  if (s.pull_mode == PullMode::kGeometric) {
    // Step to where the ray origin -> centre leaves the cube.
    double t_star = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 3; ++i) {
      if (d[i] != 0.0) t_star = std::min(t_star, (sign(d[i]) - origin[i]) / d[i]);
    }
    return Pad{t_star * d[0], t_star * d[1], t_star * d[2]};
  }
  // alma_literal: ALMA getPADPlanePoint, including its choice of the last valid face (pitfall 1).
  if (d[0] == 0.0 || d[1] == 0.0 || d[2] == 0.0) {
    return Pad{static_cast<double>(sign(d[0])), static_cast<double>(sign(d[1])),
               static_cast<double>(sign(d[2]))};
  }
  struct Face {
    int axis;
    double value;
  };
  static constexpr Face kFaces[6] = {{kA, -1.0}, {kA, 1.0}, {kP, -1.0}, {kP, 1.0}, {kD, -1.0}, {kD, 1.0}};
  Pad remembered{0.0, 0.0, 0.0};
  for (const Face& face : kFaces) {
    const double f = (face.value - origin[face.axis]) / d[face.axis];
    Pad x{origin[0] + f * d[0], origin[1] + f * d[1], origin[2] + f * d[2]};
    x[face.axis] = face.value;
    const double limit = 1.0 + 1e-12;
    if (std::fabs(x[0]) <= limit && std::fabs(x[1]) <= limit && std::fabs(x[2]) <= limit) {
      const Pad r = clamp(x);
      remembered = f > 0.0 ? r : Pad{-r[0], -r[1], -r[2]};
    }
  }
  return remembered;
}

bool in_octant(const Pad& center, const Pad& mood) {
  for (int i = 0; i < 3; ++i) {
    if (mood[i] == 0.0 || sign(center[i]) != sign(mood[i])) return false;
  }
  return true;
}

bool beyond(const Pad& center, const Pad& mood) {
  for (int i = 0; i < 3; ++i) {
    const bool past = (center[i] >= 0.0 && mood[i] >= center[i]) || (center[i] < 0.0 && mood[i] <= center[i]);
    if (!past) return false;
  }
  return true;
}

Pad move_mood(const Pad& mood, double weight, const Pad& v, bool lock, int mood_steps) {
  Pad out;
  for (int i = 0; i < 3; ++i) {
    out[i] = clamp1(mood[i] + v[i] * weight / mood_steps);
    // In the emotion's own octant a push never carries the mood across an axis plane.
    if (lock && ((mood[i] < 0.0 && out[i] > 0.0) || (mood[i] >= 0.0 && out[i] < 0.0))) out[i] = 0.0;
  }
  return out;
}

Pad emotion_phase_step(const Pad& mood, const Pad& center, double weight, const ModelSettings& s) {
  Pad m = mood;
  if (std::fabs(center[0] - m[0]) < s.snap_center && std::fabs(center[1] - m[1]) < s.snap_center &&
      std::fabs(center[2] - m[2]) < s.snap_center) {
    m = center;
  }
  static constexpr Pad kOrigin{0.0, 0.0, 0.0};
  const bool same_octant = in_octant(center, m);
  std::optional<Pad> v;
  if (same_octant && norm(center) <= norm(m)) {
    v = step_direction(center, kOrigin, s);  // push away from the origin
  } else if (beyond(center, m)) {
    v = step_direction(center, kOrigin, s);  // legacy push branch, kept for ALMA parity
  } else {
    v = step_direction(center, m, s);  // pull toward the centre
  }
  if (v) m = move_mood(m, weight, *v, same_octant, s.mood_steps);
  return m;
}

Pad return_step(const Pad& mood, const Pad& m0, const ModelSettings& s) {
  const Pad delta{m0[0] - mood[0], m0[1] - mood[1], m0[2] - mood[2]};
  if (std::fabs(delta[0]) < s.snap_default && std::fabs(delta[1]) < s.snap_default &&
      std::fabs(delta[2]) < s.snap_default) {
    return m0;
  }
  const double c = s.return_factor();
  return clamp(Pad{mood[0] + c * delta[0], mood[1] + c * delta[1], mood[2] + c * delta[2]});
}

}  // namespace nadine::affect
