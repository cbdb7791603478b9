#include "nadine/asr/speaker_attribution.h"

#include <cmath>
#include <cstdio>

namespace nadine::asr {

void SpeakerAttribution::on_faces(std::vector<FaceBearing> faces, Nanos audio_now) {
  faces_ = std::move(faces);
  faces_at_ = audio_now;
  have_faces_ = true;
}

void SpeakerAttribution::on_user_state(const std::string& user_id, bool present, bool is_active_user) {
  if (is_active_user && present) {
    active_user_ = user_id;
  } else if (user_id == active_user_) {
    active_user_.clear();
  }
}

Attribution SpeakerAttribution::attribute(std::optional<double> direction_deg, Nanos audio_now) const {
  const bool fresh = have_faces_ && audio_now - faces_at_ <= millis(config_.faces_timeout_ms);
  const std::vector<FaceBearing> none;
  const std::vector<FaceBearing>& faces = fresh ? faces_ : none;

  auto active = [&]() -> Attribution {
    for (const FaceBearing& f : faces)
      if (f.is_active && !f.user_id.empty()) return {f.user_id, "active user"};
    if (!active_user_.empty()) return {active_user_, "active user"};
    if (faces.size() == 1) return {faces.front().user_id, "single face"};
    return {"", "nobody"};
  };

  if (faces.size() < 2 || !direction_deg) return active();
  const FaceBearing* best = nullptr;
  double best_gap = 1e9;
  for (const FaceBearing& f : faces) {
    const double gap = std::abs(f.bearing_deg - *direction_deg);
    if (gap < best_gap) {
      best_gap = gap;
      best = &f;
    }
  }
  if (best != nullptr && best_gap <= config_.bearing_tolerance_deg) {
    char reason[64];
    std::snprintf(reason, sizeof reason, "face at %.1f deg", best->bearing_deg);
    return {best->user_id, reason};
  }
  return {config_.unseen_speaker_id, "unseen speaker"};
}

}  // namespace nadine::asr
