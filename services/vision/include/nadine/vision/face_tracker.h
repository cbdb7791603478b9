#pragma once
// Multi-face tracking by IoU association against constant-velocity predictions, so track ids stay
// stable while faces move and survive short occlusions.
#include <cstdint>
#include <vector>

#include "nadine/common/clock.h"
#include "nadine/vision/vision_config.h"
#include "nadine/vision/vision_types.h"

namespace nadine::vision {

struct Track {
  std::uint32_t id = 0;
  BoxPx box;              // smoothed
  BoxPx last_detection;   // raw, as detected this frame (valid when matched_now)
  float vx = 0, vy = 0;   // centre velocity, px per second
  int hits = 0;
  int detection_index = -1;  // index into this frame's detections, -1 when not seen now
  Nanos first_seen = 0;
  Nanos last_seen = 0;
  bool confirmed() const { return confirmed_; }
  bool matched_now() const { return detection_index >= 0; }
  bool confirmed_ = false;
  bool verified = true;  // a second cue agreed (always true when the tracker needs none)
};

class FaceTracker {
 public:
  // require_verification: a track is confirmed only after mark_verified(), besides confirm_hits.
  explicit FaceTracker(TrackingConfig config, bool require_verification = false)
      : config_(config), require_verification_(require_verification) {}

  // Associates this frame's boxes with the tracks; returns the tracks alive after the update
  // (unmatched ones are kept, with detection_index -1, until max_missed passes).
  const std::vector<Track>& update(const std::vector<BoxPx>& detections, Nanos now);
  const std::vector<Track>& tracks() const { return tracks_; }
  // A second cue confirmed the track's face; it is confirmed now if it has its hits.
  void mark_verified(std::uint32_t track_id);
  // Ids of tracks dropped by the last update.
  const std::vector<std::uint32_t>& dropped() const { return dropped_; }
  // Counters since construction: tracks started (every unmatched detection starts one) and confirmed.
  std::uint64_t started() const { return next_id_ - 1; }
  std::uint64_t confirmed_count() const { return confirmed_count_; }

 private:
  BoxPx predict(const Track& t, Nanos now) const;

  void confirm_if_ready(Track& t);

  TrackingConfig config_;
  bool require_verification_ = false;
  std::vector<Track> tracks_;
  std::vector<std::uint32_t> dropped_;
  std::uint32_t next_id_ = 1;
  std::uint64_t confirmed_count_ = 0;
};

}  // namespace nadine::vision
