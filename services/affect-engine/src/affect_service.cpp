#include "nadine/affect/affect_service.h"

#include <algorithm>
#include <cmath>

namespace nadine::affect {

AffectService::AffectService(const AffectConfig& config, const Clock& clock)
    : config_(config), clock_(clock), start_(clock.now()), engine_(config.model, config.personality) {}

std::int64_t AffectService::engine_ms(Nanos at) const {
  const Nanos elapsed = at - start_;
  return elapsed <= 0 ? 0 : elapsed / kNanosPerMilli;
}

Result<double> AffectService::on_appraisal(const Appraisal& appraisal) {
  return on_appraisal(appraisal, clock_.now());
}

Result<double> AffectService::on_appraisal(const Appraisal& appraisal, Nanos received) {
  Result<double> stored = engine_.on_emotion(engine_ms(received), appraisal.emotion, appraisal.intensity,
                                             appraisal.cause_user_id);
  if (!stored) ++events_rejected_;
  return stored;
}

Result<bool> AffectService::on_user_emotion(const PerceivedEmotion& perceived) {
  return on_user_emotion(perceived, clock_.now());
}

Result<bool> AffectService::on_user_emotion(const PerceivedEmotion& perceived, Nanos received) {
  if (!config_.contagion.enabled) return false;
  const std::optional<EmotionLabel> label = parse_emotion_label(perceived.emotion);
  if (!label) {
    ++events_rejected_;
    return make_error(ErrorCode::kInvalidArgument, "unknown perceived emotion '" + perceived.emotion + "'");
  }
  if (std::isnan(perceived.confidence)) {
    ++events_rejected_;
    return make_error(ErrorCode::kInvalidArgument, "perceived emotion confidence is NaN");
  }
  if (*label == EmotionLabel::kNeutral || perceived.confidence < config_.contagion.min_confidence)
    return false;
  // Late stamps count as now, as in the engine.
  const std::int64_t now = std::max(engine_ms(received), engine_.now_ms());
  if (last_contagion_ms_ && now - *last_contagion_ms_ < config_.contagion.min_interval_ms) return false;
  const double intensity = config_.contagion.gain * std::min(1.0, perceived.confidence);
  Result<double> stored = engine_.on_emotion(now, *label, intensity, perceived.user_id);
  if (!stored) return stored.error();
  last_contagion_ms_ = now;
  return true;
}

Status AffectService::restore(const EngineState& state) {
  if (state.personality != config_.personality) {
    return make_error(ErrorCode::kRejected, "the saved state belongs to another personality");
  }
  Status restored = engine_.restore_state(state);
  if (!restored) return restored;
  start_ = clock_.now() - state.now_ms * kNanosPerMilli;
  last_published_.reset();
  last_publish_ms_ = state.now_ms;
  last_contagion_ms_.reset();
  return {};
}

bool AffectService::differs(const AffectSnapshot& a, const AffectSnapshot& b) {
  return a.emotion != b.emotion || a.emotion_intensity != b.emotion_intensity ||
         a.emotion_pad != b.emotion_pad || a.emotion_cause != b.emotion_cause || a.active != b.active ||
         a.mood != b.mood || a.default_mood != b.default_mood || a.personality != b.personality ||
         a.phase != b.phase || a.last_appraisal != b.last_appraisal;
}

std::optional<AffectSnapshot> AffectService::poll() {
  const std::int64_t now = engine_ms(clock_.now());
  engine_.advance_to(now);
  AffectSnapshot current = engine_.snapshot();
  const bool periodic = !last_published_ || now - last_publish_ms_ >= config_.publish_period_ms;
  if (!periodic && !differs(current, *last_published_)) return std::nullopt;
  last_published_ = current;
  last_publish_ms_ = now;
  return current;
}

Nanos AffectService::next_wakeup() const {
  const std::int64_t next_ms = std::min(engine_.next_tick_ms(), last_publish_ms_ + config_.publish_period_ms);
  return start_ + next_ms * kNanosPerMilli;
}

}  // namespace nadine::affect
