#pragma once
// People (bodies) with OpenCV's HOG + linear SVM pedestrian detector, on a downscaled frame.
#include <opencv2/core.hpp>

#include <memory>
#include <vector>

#include "nadine/vision/vision_types.h"

namespace nadine::vision {

class PersonDetector {
 public:
  // detect_width: the frame is scaled to this width first (HOG costs ~150 ms on a full 768x576 frame).
  explicit PersonDetector(int detect_width);
  ~PersonDetector();
  // Boxes in the input frame's pixels, with the SVM margin squashed to 0..1.
  std::vector<std::pair<BoxPx, float>> detect(const cv::Mat& bgr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nadine::vision
