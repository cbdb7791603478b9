#include "nadine/affect/affect_engine.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "nadine/affect/affect_model.h"

namespace nadine::affect {
namespace {

bool in_cube(const Pad& v) {
  for (double x : v) {
    if (!(x >= -1.0 && x <= 1.0)) return false;
  }
  return true;
}

bool traits_valid(const Personality& p) {
  for (double t : p.as_array()) {
    if (!(t >= -1.0 && t <= 1.0)) return false;
  }
  return true;
}

}  // namespace

const char* to_string(MoodPhase phase) {
  switch (phase) {
    case MoodPhase::kEmotion: return "emotion";
    case MoodPhase::kReturning: return "returning";
    case MoodPhase::kAtDefault: return "at_default";
  }
  return "?";
}

Status AffectEngine::validate(const ModelSettings& s, const Personality& personality) {
  if (!traits_valid(personality)) {
    return make_error(ErrorCode::kInvalidArgument, "personality traits must each lie in [-1, 1]");
  }
  if (s.tick_ms <= 0 || s.emotion_decay_ms <= 0 || s.emotion_decay_ms % s.tick_ms != 0) {
    return make_error(ErrorCode::kInvalidArgument, "emotion_decay_ms must be a positive multiple of tick_ms");
  }
  if (s.mood_return_ms <= 4500 || s.mood_steps <= 0 || s.return_ref_ms <= 0 ||
      !(s.default_mood_impact > 0.0)) {
    return make_error(ErrorCode::kInvalidArgument, "mood return constants out of range");
  }
  const double c = s.return_factor();
  if (!(c > 0.0 && c < 1.0)) {
    return make_error(ErrorCode::kInvalidArgument, "the per-tick return factor c must lie in (0, 1)");
  }
  if (!(s.tanh_character > 0.0) || !(s.exp_end_ratio > 0.0 && s.exp_end_ratio < 1.0)) {
    return make_error(ErrorCode::kInvalidArgument, "decay constants out of range");
  }
  return {};
}

AffectEngine::AffectEngine(const ModelSettings& settings, const Personality& personality)
    : settings_(settings), settings_hash_(affect::settings_hash(settings)) {
  assert(validate(settings, personality).ok());
  next_tick_ms_ = settings_.tick_ms;
  set_personality(personality);
}

void AffectEngine::set_personality(const Personality& personality) {
  personality_ = personality;
  default_mood_ = affect::default_mood(personality, settings_.neuroticism_mode);
  mood_ = default_mood_;
  entries_.clear();
}

double AffectEngine::label_intensity(EmotionLabel label) const {
  double best = 0.0;
  for (const EmotionEntry& entry : entries_) {
    if (entry.label == label && active(entry)) best = std::max(best, entry.intensity);
  }
  return best;
}

bool AffectEngine::emotion_centre(std::array<double, kEmotionCount>& maxima, double& weight,
                                  Pad& centre) const {
  maxima.fill(0.0);
  for (const EmotionEntry& entry : entries_) {
    if (active(entry)) {
      double& slot = maxima[index_of(entry.label)];
      slot = std::max(slot, entry.intensity);
    }
  }
  weight = 0.0;
  Pad sum{0.0, 0.0, 0.0};
  for (int i = 0; i < kEmotionCount; ++i) {  // alphabetical, for bit-reproducible sums
    if (maxima[i] <= 0.0) continue;
    const Pad& pad = emotion_pad(label_at(i), settings_.pad_table);
    weight += maxima[i];
    for (int axis = 0; axis < 3; ++axis) sum[axis] += maxima[i] * pad[axis];
  }
  if (weight <= 0.0) {
    centre = {0.0, 0.0, 0.0};
    return false;
  }
  centre = {sum[0] / weight, sum[1] / weight, sum[2] / weight};
  return !(centre[0] == 0.0 && centre[1] == 0.0 && centre[2] == 0.0);
}

void AffectEngine::tick() {
  // (1) mood step from the current per-label maxima.
  std::array<double, kEmotionCount> maxima;
  double weight = 0.0;
  Pad centre;
  if (emotion_centre(maxima, weight, centre)) {
    mood_ = emotion_phase_step(mood_, centre, weight, settings_);
  } else if (mood_ != default_mood_) {
    mood_ = return_step(mood_, default_mood_, settings_);
  }
  // (2) one decay call on every entry, (3) drop the inactive ones.
  for (EmotionEntry& entry : entries_) {
    ++entry.calls;
    entry.intensity = decayed_intensity(entry.initial, entry.baseline, entry.x_end, entry.calls, settings_);
  }
  entries_.erase(std::remove_if(entries_.begin(), entries_.end(),
                                [this](const EmotionEntry& entry) { return !active(entry); }),
                 entries_.end());
  ++ticks_run_;
}

void AffectEngine::run_next_tick() {
  now_ms_ = next_tick_ms_;
  tick();
  next_tick_ms_ += settings_.tick_ms;
}

int AffectEngine::advance_to(std::int64_t t_ms) {
  int count = 0;
  while (next_tick_ms_ <= t_ms) {
    run_next_tick();
    ++count;
  }
  now_ms_ = std::max(now_ms_, t_ms);
  return count;
}

Result<double> AffectEngine::on_emotion(std::int64_t t_ms, EmotionLabel label, double raw,
                                        std::string_view cause) {
  if (std::isnan(raw)) return make_error(ErrorCode::kInvalidArgument, "emotion intensity is NaN");
  if (index_of(label) > kEmotionCount)
    return make_error(ErrorCode::kInvalidArgument, "unknown emotion label");
  advance_to(std::max(t_ms, now_ms_));  // late stamps are applied now
  raw = clamp01(raw);
  last_appraisal_ = LastAppraisal{true, now_ms_, label, raw, raw, std::string(cause)};
  if (label == EmotionLabel::kNeutral) return raw;  // nothing stored, the mood is untouched
  const double modulated = modulate(raw, label, mood_, default_mood_, personality_, settings_);
  const double baseline = personality_baseline(personality_, label, settings_);
  EmotionEntry entry;
  entry.label = label;
  entry.initial = std::max(modulated, baseline);
  entry.baseline = baseline;
  entry.intensity = entry.initial;
  entry.x_end = decay_end_call(entry.initial, baseline, settings_);
  entry.cause = std::string(cause);
  entries_.push_back(std::move(entry));
  last_appraisal_.stored_intensity = entries_.back().initial;
  return entries_.back().initial;
}

Result<double> AffectEngine::on_emotion(std::int64_t t_ms, std::string_view label, double raw,
                                        std::string_view cause) {
  const std::optional<EmotionLabel> parsed = parse_emotion_label(label);
  if (!parsed) {
    return make_error(ErrorCode::kInvalidArgument,
                      "unknown emotion label '" + std::string(label) +
                          "' (expected happiness, sadness, anger, fear, disgust, surprise or neutral)");
  }
  return on_emotion(t_ms, *parsed, raw, cause);
}

AffectSnapshot AffectEngine::snapshot() const {
  AffectSnapshot out;
  out.t_ms = now_ms_;
  std::array<double, kEmotionCount> maxima;
  const bool emotional = emotion_centre(maxima, out.emotion_weight, out.emotion_pad);
  if (out.emotion_weight <= 0.0) out.emotion_pad = {0.0, 0.0, 0.0};
  for (int i = 0; i < kEmotionCount; ++i) {
    if (maxima[i] > 0.0) out.active.push_back({label_at(i), maxima[i]});
  }
  // Dominant: highest intensity, ties in the §14 order (strict > keeps the earlier one).
  for (EmotionLabel label : kDominanceOrder) {
    const double value = maxima[index_of(label)];
    if (value > 0.0 && value > out.emotion_intensity) {
      out.emotion = label;
      out.emotion_intensity = value;
    }
  }
  if (out.emotion != EmotionLabel::kNeutral) {
    // The entry that gives the label its value (the oldest on a tie) supplies baseline and cause.
    for (const EmotionEntry& entry : entries_) {
      if (entry.label == out.emotion && active(entry) && entry.intensity == out.emotion_intensity) {
        out.emotion_baseline = entry.baseline;
        out.emotion_cause = entry.cause;
        break;
      }
    }
  }
  out.mood = mood_;
  out.mood_octant = std::string(octant_name(mood_));
  out.mood_strength = std::string(intensity_word(mood_));
  out.mood_display = display_label(mood_);
  out.mood_norm = norm(mood_);
  out.phase = emotional ? MoodPhase::kEmotion
                        : (mood_ != default_mood_ ? MoodPhase::kReturning : MoodPhase::kAtDefault);
  out.personality = personality_;
  out.neuroticism_mode = settings_.neuroticism_mode;
  out.default_mood = default_mood_;
  out.default_mood_display = display_label(default_mood_);
  out.last_appraisal = last_appraisal_;
  out.profile = settings_.profile;
  out.settings_hash = settings_hash_;
  return out;
}

EngineState AffectEngine::save_state() const {
  return EngineState{now_ms_, next_tick_ms_, personality_, mood_, default_mood_, entries_, last_appraisal_};
}

Status AffectEngine::restore_state(const EngineState& state) {
  if (!traits_valid(state.personality))
    return make_error(ErrorCode::kMalformed, "state: personality out of range");
  if (!in_cube(state.mood) || !in_cube(state.default_mood)) {
    return make_error(ErrorCode::kMalformed, "state: mood outside [-1, 1]^3");
  }
  if (state.next_tick_ms <= 0 || state.next_tick_ms % settings_.tick_ms != 0 ||
      state.next_tick_ms > state.now_ms + settings_.tick_ms || state.now_ms < 0) {
    return make_error(ErrorCode::kMalformed, "state: tick time does not fit the tick period");
  }
  for (const EmotionEntry& entry : state.entries) {
    if (index_of(entry.label) >= kEmotionCount || !(entry.initial >= 0.0 && entry.initial <= 1.0) ||
        !(entry.baseline >= 0.0 && entry.baseline <= entry.initial) ||
        !(entry.intensity >= entry.baseline && entry.intensity <= 1.0) || entry.calls < 0 ||
        entry.x_end < 0) {
      return make_error(ErrorCode::kMalformed, "state: malformed emotion entry");
    }
  }
  now_ms_ = state.now_ms;
  next_tick_ms_ = state.next_tick_ms;
  personality_ = state.personality;
  mood_ = state.mood;
  default_mood_ = state.default_mood;
  entries_ = state.entries;
  last_appraisal_ = state.last_appraisal;
  return {};
}

}  // namespace nadine::affect
