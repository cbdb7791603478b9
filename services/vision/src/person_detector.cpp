#include "nadine/vision/person_detector.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include <cmath>

namespace nadine::vision {

struct PersonDetector::Impl {
  cv::HOGDescriptor hog;
  int detect_width = 320;
};

PersonDetector::PersonDetector(int detect_width) : impl_(std::make_unique<Impl>()) {
  impl_->hog.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector());
  impl_->detect_width = detect_width;
}
PersonDetector::~PersonDetector() = default;

std::vector<std::pair<BoxPx, float>> PersonDetector::detect(const cv::Mat& bgr) {
  std::vector<std::pair<BoxPx, float>> out;
  if (bgr.empty()) return out;
  double scale = 1.0;
  cv::Mat input = bgr;
  if (impl_->detect_width > 0 && bgr.cols > impl_->detect_width) {
    scale = static_cast<double>(impl_->detect_width) / bgr.cols;
    cv::resize(bgr, input, cv::Size(), scale, scale, cv::INTER_AREA);
  }
  // The default window is 64x128: anything smaller cannot hold a person.
  if (input.cols < 64 || input.rows < 128) return out;
  std::vector<cv::Rect> rects;
  std::vector<double> weights;
  impl_->hog.detectMultiScale(input, rects, weights, 0, cv::Size(8, 8), cv::Size(), 1.05, 2);
  for (std::size_t i = 0; i < rects.size(); ++i) {
    const auto& r = rects[i];
    const double w = i < weights.size() ? weights[i] : 0.0;
    out.push_back({BoxPx{static_cast<float>(r.x / scale), static_cast<float>(r.y / scale),
                         static_cast<float>(r.width / scale), static_cast<float>(r.height / scale)},
                   static_cast<float>(1.0 / (1.0 + std::exp(-w)))});
  }
  return out;
}

}  // namespace nadine::vision
