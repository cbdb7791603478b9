// The only translation unit that includes dlib.
#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>

#include <filesystem>

#include "nadine/vision/landmarks.h"

namespace nadine::vision {
namespace {

dlib::rectangle to_dlib(const BoxPx& b) {
  return dlib::rectangle(static_cast<long>(b.x), static_cast<long>(b.y), static_cast<long>(b.x + b.width - 1),
                         static_cast<long>(b.y + b.height - 1));
}

class DlibLandmarkPredictor final : public LandmarkPredictor {
 public:
  dlib::shape_predictor predictor;

  Landmarks predict(const cv::Mat& image, const BoxPx& box) const override {
    Landmarks out{};
    dlib::full_object_detection shape;
    if (image.channels() == 3) {
      dlib::cv_image<dlib::bgr_pixel> view(image);
      shape = predictor(view, to_dlib(box));
    } else {
      dlib::cv_image<unsigned char> view(image);
      shape = predictor(view, to_dlib(box));
    }
    for (unsigned long i = 0; i < shape.num_parts() && i < out.size(); ++i) {
      out[i] = cv::Point2f(static_cast<float>(shape.part(i).x()), static_cast<float>(shape.part(i).y()));
    }
    return out;
  }
};

class DlibHogDetectorImpl final : public DlibHogDetector {
 public:
  explicit DlibHogDetectorImpl(bool upsample) : upsample_(upsample), detector_(dlib::get_frontal_face_detector()) {}

  std::vector<std::pair<BoxPx, float>> detect(const cv::Mat& gray, double adjust_threshold) override {
    dlib::array2d<unsigned char> img;
    dlib::assign_image(img, dlib::cv_image<unsigned char>(gray));
    double scale = 1.0;
    if (upsample_) {
      dlib::pyramid_up(img);
      scale = 0.5;
    }
    std::vector<dlib::rect_detection> found;
    detector_(img, found, adjust_threshold);
    std::vector<std::pair<BoxPx, float>> out;
    for (const auto& d : found) {
      const auto& r = d.rect;
      out.push_back({BoxPx{static_cast<float>(r.left() * scale), static_cast<float>(r.top() * scale),
                           static_cast<float>(r.width() * scale), static_cast<float>(r.height() * scale)},
                     static_cast<float>(d.detection_confidence)});
    }
    return out;
  }

 private:
  bool upsample_;
  dlib::frontal_face_detector detector_;
};

}  // namespace

Result<std::unique_ptr<LandmarkPredictor>> LandmarkPredictor::create(const std::string& model_path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(model_path, ec)) {
    return make_error(ErrorCode::kNotFound, "landmark model " + model_path +
                                                " does not exist (Debian package libdlib-data)");
  }
  auto out = std::make_unique<DlibLandmarkPredictor>();
  try {
    dlib::deserialize(model_path) >> out->predictor;
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kMalformed, "landmark model " + model_path + ": " + e.what());
  }
  if (out->predictor.num_parts() != 68) {
    return make_error(ErrorCode::kMalformed, "landmark model " + model_path + " has " +
                                                 std::to_string(out->predictor.num_parts()) + " points, not 68");
  }
  return std::unique_ptr<LandmarkPredictor>(std::move(out));
}

std::unique_ptr<DlibHogDetector> DlibHogDetector::create(bool upsample) {
  return std::make_unique<DlibHogDetectorImpl>(upsample);
}

}  // namespace nadine::vision
