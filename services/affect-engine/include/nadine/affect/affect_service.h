#pragma once
// AffectService: the affect-engine service without DDS. The adapter hands it appraisals and
// perceived user emotions and calls poll() often; poll() returns the state to publish on
// affect/state (on every change, and at least every publish_period_ms).
#include <cstdint>
#include <optional>
#include <string>

#include "nadine/affect/affect_config.h"
#include "nadine/affect/affect_engine.h"
#include "nadine/common/clock.h"
#include "nadine/common/result.h"

namespace nadine::affect {

// The appraisal part of dialogue/robot_response.
struct Appraisal {
  std::string emotion;  // happiness, sadness, anger, fear, disgust, surprise, neutral
  double intensity = 0.0;
  std::string cause_user_id;
};

// The emotion part of perception/user_state, for contagion.
struct PerceivedEmotion {
  std::string user_id;
  std::string emotion;
  double confidence = 1.0;
};

class AffectService {
 public:
  // Engine time 0 is the clock's time at construction. The clock must outlive the service.
  AffectService(const AffectConfig& config, const Clock& clock);

  // Feeds one appraisal in at the clock's current time, or at `received` (a time on the clock's
  // line, e.g. when the sample arrived; earlier than the engine's time means "now"). Returns the
  // stored intensity.
  Result<double> on_appraisal(const Appraisal& appraisal);
  Result<double> on_appraisal(const Appraisal& appraisal, Nanos received);
  // Contagion: returns true if the perceived emotion became an event (enabled, non-neutral,
  // confident enough, and at least min_interval_ms after the previous contagion event).
  Result<bool> on_user_emotion(const PerceivedEmotion& perceived);
  Result<bool> on_user_emotion(const PerceivedEmotion& perceived, Nanos received);

  // Runs due ticks; returns the snapshot to publish if it changed since the last published one or
  // the publish period has passed, else nullopt.
  std::optional<AffectSnapshot> poll();
  // When poll() next has work (the next tick or periodic publish), on the clock's time line.
  Nanos next_wakeup() const;
  // A snapshot's engine time on the clock's time line (the affect/state stamp).
  Nanos stamp_of(const AffectSnapshot& snapshot) const { return start_ + snapshot.t_ms * kNanosPerMilli; }

  // Continues from a saved state (spec §10). Engine time resumes at the state's time: the time the
  // service was down is skipped, so the mood neither returned nor decayed meanwhile. Rejects a
  // state of another personality (a new personality resets the mood, as set_personality does).
  Status restore(const EngineState& state);
  EngineState save_state() const { return engine_.save_state(); }

  const AffectEngine& engine() const { return engine_; }
  const AffectConfig& config() const { return config_; }
  std::int64_t events_rejected() const { return events_rejected_; }

 private:
  std::int64_t engine_ms(Nanos at) const;
  // True if `a` and `b` differ in anything affect/state carries (the stamp aside).
  static bool differs(const AffectSnapshot& a, const AffectSnapshot& b);

  AffectConfig config_;
  const Clock& clock_;
  Nanos start_;
  AffectEngine engine_;
  std::optional<AffectSnapshot> last_published_;
  std::int64_t last_publish_ms_ = 0;
  std::optional<std::int64_t> last_contagion_ms_;
  std::int64_t events_rejected_ = 0;
};

}  // namespace nadine::affect
