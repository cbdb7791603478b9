#pragma once
// The whole vision service without DDS: frame in -> faces (tracked, identified, located, with an
// expression) and user-state changes out. Detection and tracking run on every frame; identity,
// landmarks/expression and person detection at their own, lower rates per the config.
#include <opencv2/core.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "nadine/common/clock.h"
#include "nadine/common/result.h"
#include "nadine/vision/vision_config.h"
#include "nadine/vision/vision_types.h"

namespace nadine::vision {

class FaceDetector;
class FaceVerifier;
class FaceTracker;
class FaceGallery;
class IdentityResolver;
class LandmarkPredictor;
class FerPlusClassifier;
class PersonDetector;
class UserStateTracker;
class BaselineEstimator;
class ExpressionSmoother;
struct ExpressionFeatures;

// CPU time (this thread) per stage in one process() call, milliseconds (0 when the stage did not run).
struct StageTimes {
  bool full_detection = false;  // a full-frame face search (else only near the tracks)
  double decode_ms = 0, detect_ms = 0, verify_ms = 0, track_ms = 0, identity_ms = 0, expression_ms = 0, people_ms = 0, total_ms = 0;
  int identity_runs = 0, expression_runs = 0, verify_runs = 0;
  bool people_ran = false;
};

struct VisionOutput {
  std::vector<FaceObservation> faces;  // confirmed tracks seen in this frame
  std::vector<BoxPx> detections;       // every box the detector accepted this frame (before tracking)
  std::vector<PersonObservation> people;  // latest HOG result (refreshed when people_updated)
  bool people_updated = false;
  std::vector<UserStateEvent> user_events;
  StageTimes times;
};

// Decodes a sensor/video_frame payload ("jpeg", "bgr8", "gray8") into a BGR image.
Result<cv::Mat> decode_video_frame(const std::string& encoding, int width, int height,
                                   const std::uint8_t* data, std::size_t size);

class VisionPipeline {
 public:
  // Loads cascades, models and the gallery; any missing file is an error naming it.
  static Result<std::unique_ptr<VisionPipeline>> create(const VisionConfig& config);
  ~VisionPipeline();

  VisionOutput process(const cv::Mat& bgr, Nanos now);
  // memory/event "forget": the user's gallery entries go and a final user_state (present false) is
  // returned if they were present.
  Result<std::vector<UserStateEvent>> forget(const std::string& user_id, Nanos now);
  Status set_name(const std::string& user_id, const std::string& name);
  void set_voice_direction(float bearing_rad, Nanos now);

  const FaceGallery& gallery() const { return *gallery_; }
  const VisionConfig& config() const { return config_; }
  std::string active_user() const;
  // Tracks started so far (tentative ones included) and how many of them were confirmed.
  std::uint64_t tracks_started() const;
  std::uint64_t tracks_confirmed() const;

 private:
  struct TrackState;
  VisionPipeline(VisionConfig config);

  VisionConfig config_;
  std::unique_ptr<FaceDetector> detector_;
  std::unique_ptr<FaceVerifier> verifier_;  // null: detections need no second cue
  std::unique_ptr<FaceTracker> tracker_;
  std::unique_ptr<FaceGallery> gallery_;
  std::unique_ptr<IdentityResolver> identity_;
  std::unique_ptr<LandmarkPredictor> landmarks_;
  std::unique_ptr<FerPlusClassifier> ferplus_;
  std::unique_ptr<PersonDetector> people_;
  std::unique_ptr<UserStateTracker> users_;
  std::map<std::uint32_t, std::unique_ptr<TrackState>> track_states_;
  std::map<std::string, std::unique_ptr<BaselineEstimator>> baselines_;  // by user id, or "t<track>"
  std::vector<PersonObservation> last_people_;
  Nanos last_people_run_ = -1;
  Nanos last_full_detection_ = -1;
};

}  // namespace nadine::vision
