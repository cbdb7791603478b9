#pragma once
// Face detection behind one interface: Debian's Haar/LBP cascades (default), dlib's HOG detector,
// or YuNet (cv::FaceDetectorYN) when a model is configured.
#include <opencv2/core.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nadine/common/result.h"
#include "nadine/vision/vision_config.h"
#include "nadine/vision/vision_types.h"

namespace nadine::vision {

struct FaceDetection {
  BoxPx box;
  float score = 1;
  // YuNet's row (x, y, w, h, 5 landmarks, score: 15 floats), in frame pixels; SFace aligns with it.
  std::optional<cv::Mat> yunet_row;
};

class FaceDetector {
 public:
  virtual ~FaceDetector() = default;
  // `bgr` is the full frame; boxes come back in its pixels.
  virtual std::vector<FaceDetection> detect(const cv::Mat& bgr) = 0;
  // Searches only around known faces (each box widened 2x, sizes 0.6x..1.7x), at full resolution:
  // the cheap per-frame step between full-frame searches. Default: detect() on each region.
  virtual std::vector<FaceDetection> detect_near(const cv::Mat& bgr, const std::vector<BoxPx>& around);
  virtual std::string name() const = 0;
};

// Builds the configured detector; a missing cascade or model file is an error naming it.
Result<std::unique_ptr<FaceDetector>> make_face_detector(const DetectionConfig& config);

// A second, independent cue for a new face: dlib's HOG detector run on the region around a
// cascade's box. Cascades fire on textures (folds of clothes, hair, foliage); HOG on gradients
// of the whole face, so the two rarely agree on the same wrong window.
class FaceVerifier {
 public:
  virtual ~FaceVerifier() = default;
  // True when the verifier also sees a face of about this size at about this place.
  virtual bool confirms(const cv::Mat& bgr, const BoxPx& box) = 0;
};
// nullptr when the config needs no verifier (verify "none", or a detector that is not a cascade).
std::unique_ptr<FaceVerifier> make_face_verifier(const DetectionConfig& config);

// The search region around a face box: widened `factor` times about its centre, clipped to the frame.
cv::Rect search_region(const BoxPx& box, double factor, const cv::Size& frame);
// Drops boxes that overlap a better-scored one by more than `max_iou`.
std::vector<FaceDetection> suppress_overlaps(std::vector<FaceDetection> detections, float max_iou);

// Grey, histogram-equalised copy of a BGR or grey image (what cascades and LBPH want).
cv::Mat to_equalized_gray(const cv::Mat& image);

}  // namespace nadine::vision
