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
};

class FaceTracker {
 public:
  explicit FaceTracker(TrackingConfig config) : config_(config) {}

  // Associates this frame's boxes with the tracks; returns the tracks alive after the update
  // (unmatched ones are kept, with detection_index -1, until max_missed passes).
  const std::vector<Track>& update(const std::vector<BoxPx>& detections, Nanos now);
  const std::vector<Track>& tracks() const { return tracks_; }
  // Ids of tracks dropped by the last update.
  const std::vector<std::uint32_t>& dropped() const { return dropped_; }

 private:
  BoxPx predict(const Track& t, Nanos now) const;

  TrackingConfig config_;
  std::vector<Track> tracks_;
  std::vector<std::uint32_t> dropped_;
  std::uint32_t next_id_ = 1;
};

}  // namespace nadine::vision
