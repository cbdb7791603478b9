#include "nadine/vision/face_detector.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <opencv2/objdetect/face.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "nadine/vision/landmarks.h"

namespace nadine::vision {

namespace {

constexpr const char* kDefaultHaar = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml";
constexpr const char* kDefaultLbp = "/usr/share/opencv4/lbpcascades/lbpcascade_frontalface.xml";

// Scale factor that brings a frame down to `detect_width` (1 when it is already narrower).
double detection_scale(const cv::Mat& image, int detect_width) {
  if (detect_width <= 0 || image.cols <= detect_width) return 1.0;
  return static_cast<double>(detect_width) / image.cols;
}

// Grey at detection scale with the configured contrast step. Local (CLAHE) rather than global
// equalisation: a large flat background skews the global histogram and the cascade then misses
// faces it finds in the raw image.
cv::Mat scaled_gray(const cv::Mat& bgr, double scale, const std::string& contrast) {
  cv::Mat gray;
  if (bgr.channels() == 3) cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  else gray = bgr;
  if (scale != 1.0) cv::resize(gray, gray, cv::Size(), scale, scale, cv::INTER_AREA);
  cv::Mat out;
  if (contrast == "clahe") cv::createCLAHE(2.0, cv::Size(8, 8))->apply(gray, out);
  else if (contrast == "equalize") cv::equalizeHist(gray, out);
  else out = gray.clone();
  return out;
}

}  // namespace

cv::Rect search_region(const BoxPx& box, double factor, const cv::Size& frame) {
  const double w = box.width * factor, h = box.height * factor;
  const cv::Rect r(static_cast<int>(box.cx() - w / 2), static_cast<int>(box.cy() - h / 2), static_cast<int>(w),
                   static_cast<int>(h));
  return r & cv::Rect(0, 0, frame.width, frame.height);
}

std::vector<FaceDetection> suppress_overlaps(std::vector<FaceDetection> detections, float max_iou) {
  std::sort(detections.begin(), detections.end(), [](const auto& a, const auto& b) { return a.score > b.score; });
  std::vector<FaceDetection> kept;
  for (auto& d : detections) {
    bool overlaps = false;
    for (const auto& k : kept) overlaps = overlaps || iou(k.box, d.box) > max_iou;
    if (!overlaps) kept.push_back(std::move(d));
  }
  return kept;
}

std::vector<FaceDetection> FaceDetector::detect_near(const cv::Mat& bgr, const std::vector<BoxPx>& around) {
  std::vector<FaceDetection> out;
  for (const auto& box : around) {
    const cv::Rect region = search_region(box, 2.0, bgr.size());
    if (region.width < 16 || region.height < 16) continue;
    for (auto d : detect(bgr(region))) {
      d.box.x += static_cast<float>(region.x);
      d.box.y += static_cast<float>(region.y);
      if (d.yunet_row) {
        for (int k = 0; k < 14; k += 2) {
          d.yunet_row->at<float>(0, k) += static_cast<float>(region.x);
          d.yunet_row->at<float>(0, k + 1) += static_cast<float>(region.y);
        }
      }
      out.push_back(std::move(d));
    }
  }
  return suppress_overlaps(std::move(out), 0.5f);
}

namespace {

class CascadeDetector final : public FaceDetector {
 public:
  CascadeDetector(DetectionConfig config, std::string name) : config_(std::move(config)), name_(std::move(name)) {}
  bool load(const std::string& path) { return cascade_.load(path); }

  std::vector<FaceDetection> detect(const cv::Mat& bgr) override {
    std::vector<FaceDetection> out;
    if (bgr.empty()) return out;
    const double scale = detection_scale(bgr, config_.detect_width);
    cv::Mat gray = scaled_gray(bgr, scale, config_.contrast);
    const int min_px = std::max(12, static_cast<int>(config_.min_face_px * scale));
    std::vector<cv::Rect> rects;
    std::vector<int> votes;
    cascade_.detectMultiScale(gray, rects, votes, config_.scale_factor, config_.min_neighbors, 0,
                              cv::Size(min_px, min_px));
    append(rects, votes, scale, 0, 0, out);
    return out;
  }

  std::vector<FaceDetection> detect_near(const cv::Mat& bgr, const std::vector<BoxPx>& around) override {
    std::vector<FaceDetection> out;
    for (const auto& box : around) {
      const cv::Rect region = search_region(box, 2.0, bgr.size());
      if (region.width < 24 || region.height < 24) continue;
      // Full resolution inside the region, only sizes near the known face: a few hundred windows.
      cv::Mat gray = scaled_gray(bgr(region), 1.0, config_.contrast);
      const int min_px = std::max(20, static_cast<int>(box.width * 0.6f));
      const int max_px = std::max(min_px + 1, static_cast<int>(box.width * 1.7f));
      std::vector<cv::Rect> rects;
      std::vector<int> votes;
      cascade_.detectMultiScale(gray, rects, votes, config_.scale_factor, config_.min_neighbors, 0,
                                cv::Size(min_px, min_px), cv::Size(max_px, max_px));
      append(rects, votes, 1.0, region.x, region.y, out);
    }
    return suppress_overlaps(std::move(out), 0.5f);
  }
  std::string name() const override { return name_; }

 private:
  static void append(const std::vector<cv::Rect>& rects, const std::vector<int>& votes, double scale, int dx, int dy,
                     std::vector<FaceDetection>& out) {
    for (std::size_t i = 0; i < rects.size(); ++i) {
      const auto& r = rects[i];
      FaceDetection d;
      d.box = BoxPx{static_cast<float>(r.x / scale + dx), static_cast<float>(r.y / scale + dy),
                    static_cast<float>(r.width / scale), static_cast<float>(r.height / scale)};
      // More neighbours = more confident; squash to 0..1.
      d.score = i < votes.size() ? static_cast<float>(votes[i]) / static_cast<float>(votes[i] + 5) : 0.5f;
      out.push_back(std::move(d));
    }
  }

  DetectionConfig config_;
  std::string name_;
  cv::CascadeClassifier cascade_;
};

// dlib's HOG boxes are tighter than the cascades' (brows to chin): on dlib's 43 example faces the
// Haar box of the same face is 1.16x as wide, its centre 0.05 widths higher. HOG boxes are widened
// to the cascade framing so the gallery's crops, the thresholds calibrated on them and the
// distance-from-width estimate mean the same whichever detector runs.
BoxPx cascade_framing(const BoxPx& hog) {
  constexpr float kWidthRatio = 1.16f, kCentreUp = 0.05f;
  const float w = hog.width * kWidthRatio, h = hog.height * kWidthRatio;
  const float cx = hog.cx(), cy = hog.cy() - kCentreUp * hog.width;
  return BoxPx{cx - w / 2, cy - h / 2, w, h};
}

class HogDetector final : public FaceDetector {
 public:
  explicit HogDetector(DetectionConfig config)
      : config_(std::move(config)), hog_(DlibHogDetector::create(true)), hog_plain_(DlibHogDetector::create(false)) {}

  std::vector<FaceDetection> detect(const cv::Mat& bgr) override {
    std::vector<FaceDetection> out;
    if (bgr.empty()) return out;
    const double scale = detection_scale(bgr, config_.detect_width);
    cv::Mat gray = scaled_gray(bgr, scale, config_.contrast);
    for (const auto& [box, score] : hog_->detect(gray)) {
      FaceDetection d;
      d.box = cascade_framing(BoxPx{static_cast<float>(box.x / scale), static_cast<float>(box.y / scale),
                                    static_cast<float>(box.width / scale), static_cast<float>(box.height / scale)});
      if (d.box.width < config_.min_face_px) continue;
      d.score = 1.0f / (1.0f + std::exp(-score));
      out.push_back(std::move(d));
    }
    return out;
  }
  // Each region is scaled so the known face is about kNearFacePx wide and searched without
  // upsampling: dlib's 80 px window then covers faces from ~0.75x to the region's size, at a
  // fraction of the cost of upsampling a region twice the face's size.
  std::vector<FaceDetection> detect_near(const cv::Mat& bgr, const std::vector<BoxPx>& around) override {
    constexpr float kNearFacePx = 110;
    std::vector<FaceDetection> out;
    for (const auto& box : around) {
      const cv::Rect region = search_region(box, 2.0, bgr.size());
      if (region.width < 24 || region.height < 24 || box.width <= 0) continue;
      const double scale = std::clamp(static_cast<double>(kNearFacePx / box.width), 0.2, 3.0);
      cv::Mat gray = scaled_gray(bgr(region), scale, config_.contrast);
      if (gray.cols < 80 || gray.rows < 80) continue;
      for (const auto& [found, score] : hog_plain_->detect(gray)) {
        FaceDetection d;
        d.box = cascade_framing(BoxPx{static_cast<float>(found.x / scale + region.x),
                                      static_cast<float>(found.y / scale + region.y),
                                      static_cast<float>(found.width / scale), static_cast<float>(found.height / scale)});
        if (d.box.width < config_.min_face_px || d.box.width > box.width * 1.7f) continue;
        d.score = 1.0f / (1.0f + std::exp(-score));
        out.push_back(std::move(d));
      }
    }
    return suppress_overlaps(std::move(out), 0.5f);
  }
  std::string name() const override { return "dlib_hog"; }

 private:
  DetectionConfig config_;
  std::unique_ptr<DlibHogDetector> hog_;        // full frames: upsampled 2x for faces down to ~40 px
  std::unique_ptr<DlibHogDetector> hog_plain_;  // regions already scaled to the face
};

class YuNetDetector final : public FaceDetector {
 public:
  explicit YuNetDetector(DetectionConfig config) : config_(std::move(config)) {}
  Status load() {
    try {
      net_ = cv::FaceDetectorYN::create(config_.yunet_model, "", cv::Size(320, 320),
                                        static_cast<float>(config_.yunet_score), 0.3f, 5000);
    } catch (const cv::Exception& e) {
      return make_error(ErrorCode::kMalformed, "YuNet model " + config_.yunet_model + ": " + e.what());
    }
    if (!net_) return make_error(ErrorCode::kMalformed, "YuNet model " + config_.yunet_model + " did not load");
    return {};
  }

  std::vector<FaceDetection> detect(const cv::Mat& bgr) override {
    std::vector<FaceDetection> out;
    if (bgr.empty()) return out;
    const double scale = detection_scale(bgr, config_.detect_width);
    cv::Mat input = bgr;
    if (input.channels() == 1) cv::cvtColor(input, input, cv::COLOR_GRAY2BGR);
    if (scale != 1.0) cv::resize(input, input, cv::Size(), scale, scale, cv::INTER_AREA);
    net_->setInputSize(input.size());
    cv::Mat faces;
    try {
      net_->detect(input, faces);
    } catch (const cv::Exception&) {
      return out;
    }
    for (int i = 0; i < faces.rows; ++i) {
      cv::Mat row = faces.row(i).clone();
      for (int k = 0; k < 14; ++k) row.at<float>(0, k) /= static_cast<float>(scale);
      FaceDetection d;
      d.box = BoxPx{row.at<float>(0, 0), row.at<float>(0, 1), row.at<float>(0, 2), row.at<float>(0, 3)};
      if (d.box.width < config_.min_face_px) continue;
      d.score = row.at<float>(0, 14);
      d.yunet_row = row;
      out.push_back(std::move(d));
    }
    return out;
  }
  std::string name() const override { return "yunet"; }

 private:
  DetectionConfig config_;
  cv::Ptr<cv::FaceDetectorYN> net_;
};

// HOG on the region around the candidate, scaled so the face is about kFacePx wide (dlib's window
// is 80 px), with a lenient threshold: the cascade already found it, HOG only has to agree.
class HogVerifier final : public FaceVerifier {
 public:
  explicit HogVerifier(std::string contrast) : contrast_(std::move(contrast)), hog_(DlibHogDetector::create(false)) {}

  bool confirms(const cv::Mat& bgr, const BoxPx& box) override {
    constexpr float kFacePx = 110;
    constexpr double kAdjustThreshold = -0.3;
    const cv::Rect region = search_region(box, 1.8, bgr.size());
    if (region.width < 16 || region.height < 16 || box.width <= 0) return false;
    const double scale = std::clamp(static_cast<double>(kFacePx / box.width), 0.2, 4.0);
    cv::Mat gray = scaled_gray(bgr(region), scale, contrast_);
    if (gray.cols < 80 || gray.rows < 80) return false;
    for (const auto& [found, score] : hog_->detect(gray, kAdjustThreshold)) {
      const BoxPx seen = cascade_framing(BoxPx{static_cast<float>(found.x / scale + region.x),
                                               static_cast<float>(found.y / scale + region.y),
                                               static_cast<float>(found.width / scale),
                                               static_cast<float>(found.height / scale)});
      if (iou(seen, box) >= 0.5f) return true;
    }
    return false;
  }

 private:
  std::string contrast_;
  std::unique_ptr<DlibHogDetector> hog_;
};

}  // namespace

std::unique_ptr<FaceVerifier> make_face_verifier(const DetectionConfig& config) {
  const bool cascade = config.yunet_model.empty() && (config.detector == "haar" || config.detector == "lbp");
  if (!cascade || config.verify == "none") return nullptr;
  return std::make_unique<HogVerifier>(config.contrast);
}

cv::Mat to_equalized_gray(const cv::Mat& image) {
  cv::Mat gray;
  if (image.channels() == 3) cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  else if (image.channels() == 4) cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
  else gray = image.clone();
  cv::equalizeHist(gray, gray);
  return gray;
}

Result<std::unique_ptr<FaceDetector>> make_face_detector(const DetectionConfig& config) {
  std::error_code ec;
  if (!config.yunet_model.empty() || config.detector == "yunet") {
    if (config.yunet_model.empty()) return make_error(ErrorCode::kInvalidArgument, "detector yunet needs yunet_model");
    if (!std::filesystem::is_regular_file(config.yunet_model, ec)) {
      return make_error(ErrorCode::kNotFound, "YuNet model " + config.yunet_model + " does not exist");
    }
    auto detector = std::make_unique<YuNetDetector>(config);
    if (auto loaded = detector->load(); !loaded) return loaded.error();
    return std::unique_ptr<FaceDetector>(std::move(detector));
  }
  if (config.detector == "dlib_hog") return std::unique_ptr<FaceDetector>(std::make_unique<HogDetector>(config));
  if (config.detector != "haar" && config.detector != "lbp") {
    return make_error(ErrorCode::kInvalidArgument, "unknown face detector '" + config.detector + "'");
  }
  std::string path = config.cascade_path;
  if (path.empty()) path = config.detector == "lbp" ? kDefaultLbp : kDefaultHaar;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return make_error(ErrorCode::kNotFound, "cascade " + path + " does not exist (Debian package opencv-data)");
  }
  auto detector = std::make_unique<CascadeDetector>(config, config.detector);
  if (!detector->load(path)) return make_error(ErrorCode::kMalformed, "cascade " + path + " does not load");
  return std::unique_ptr<FaceDetector>(std::move(detector));
}

}  // namespace nadine::vision
