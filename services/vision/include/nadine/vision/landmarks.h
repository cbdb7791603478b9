#pragma once
// dlib's 68-point shape predictor and HOG face detector. dlib is included by one .cpp only
// (dlib_backend.cpp): its headers cost ~9 s per translation unit.
#include <opencv2/core.hpp>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "nadine/common/result.h"
#include "nadine/vision/vision_types.h"

namespace nadine::vision {

// iBUG 300-W order: jaw 0-16, brows 17-26, nose 27-35, eyes 36-47, lips 48-67.
using Landmarks = std::array<cv::Point2f, 68>;

class LandmarkPredictor {
 public:
  // Loads the model once (~1 s for Debian's 95 MiB file). kNotFound/kMalformed on a bad path.
  static Result<std::unique_ptr<LandmarkPredictor>> create(const std::string& model_path);
  virtual ~LandmarkPredictor() = default;
  // 68 points for the face in `box` of a grey or BGR image, in image pixels.
  virtual Landmarks predict(const cv::Mat& image, const BoxPx& box) const = 0;
};

class DlibHogDetector {
 public:
  static std::unique_ptr<DlibHogDetector> create(bool upsample);
  virtual ~DlibHogDetector() = default;
  // Boxes with their SVM score; `adjust_threshold` < 0 accepts weaker windows (dlib's own default 0).
  virtual std::vector<std::pair<BoxPx, float>> detect(const cv::Mat& gray, double adjust_threshold = 0.0) = 0;
};

}  // namespace nadine::vision
