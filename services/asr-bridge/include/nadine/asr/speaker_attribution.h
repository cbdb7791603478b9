#pragma once
// Who said it: with one candidate (or no usable direction) the active user; with several faces in
// view and a voice direction, the face whose bearing is closest to it within a tolerance, else an
// unseen speaker (perception.md §8).
#include <optional>
#include <string>
#include <vector>

#include "nadine/common/clock.h"

namespace nadine::asr {

struct FaceBearing {
  std::string user_id;  // may be empty for a face not yet identified
  double bearing_deg = 0;  // perception/faces convention, as the voice direction: + to the robot's left
  bool is_active = false;
};

struct AttributionConfig {
  double bearing_tolerance_deg = 15.0;
  std::uint32_t faces_timeout_ms = 2000;  // faces older than this are forgotten
  std::string unseen_speaker_id;          // user_id for a voice from where no face is ("" = unknown)
};

struct Attribution {
  std::string user_id;
  std::string reason;  // "active user", "face at 12.3 deg", "single face", "unseen speaker", "nobody"
};

class SpeakerAttribution {
 public:
  explicit SpeakerAttribution(AttributionConfig config) : config_(config) {}

  void on_faces(std::vector<FaceBearing> faces, Nanos audio_now);
  // From perception/user_state: the user the agent is talking to.
  void on_user_state(const std::string& user_id, bool present, bool is_active_user);
  Attribution attribute(std::optional<double> direction_deg, Nanos audio_now) const;

 private:
  AttributionConfig config_;
  std::vector<FaceBearing> faces_;
  Nanos faces_at_ = 0;
  bool have_faces_ = false;
  std::string active_user_;
};

}  // namespace nadine::asr
