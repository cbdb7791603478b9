#pragma once
// FaceCrops: a small JPEG of each known person's face for the dashboard's people panel, cut from
// the camera frames (sensor/video_frame) at the boxes vision reports for them (perception/faces).
// Frames are kept as they arrive (bytes only, a few per camera); a frame is decoded only when a
// face of a known user is reported on it and that user's crop is older than `min_interval`.
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "nadine/common/clock.h"

namespace nadine::dashboard {

struct FaceBox {
  std::string user_id;  // "" while unknown: no crop
  float x = 0, y = 0, width = 0, height = 0;  // pixels, top-left corner
};

class FaceCrops {
 public:
  explicit FaceCrops(const Clock& clock, Nanos min_interval = 1'000'000'000, int size_px = 96);

  // encoding: "jpeg", "bgr8" or "gray8" (as sensor/video_frame carries them).
  void on_frame(std::uint32_t camera_id, std::uint32_t seq, const std::string& encoding, int width, int height,
                const std::vector<std::uint8_t>& data);
  // The faces vision found on frame `seq` of `camera_id`.
  void on_faces(std::uint32_t camera_id, std::uint32_t seq, const std::vector<FaceBox>& faces);

  // The newest crop of `user_id` as JPEG bytes.
  std::optional<std::string> jpeg_of(const std::string& user_id) const;
  // Forgets a person's crop (memory/event forget).
  void forget(const std::string& user_id);

 private:
  struct Frame {
    std::uint32_t seq = 0;
    std::string encoding;
    int width = 0, height = 0;
    std::vector<std::uint8_t> data;
  };
  struct Crop {
    std::string jpeg;
    Nanos made = 0;
  };

  const Clock& clock_;
  const Nanos min_interval_;
  const int size_px_;
  mutable std::mutex mutex_;
  std::map<std::uint32_t, std::deque<Frame>> frames_;  // newest last, a few per camera
  std::map<std::string, Crop> crops_;
};

}  // namespace nadine::dashboard
