#include "nadine/vision/face_detector.h"

#include <cmath>

#include "test_images.h"

using namespace nadine;
using namespace nadine::vision;
using namespace nadine::vision::test;

namespace {

DetectionConfig spec_settings(const std::string& detector) {
  // perception.md §3 measurement settings: equalised grey, 1.1, 3 neighbours, 24 px, full size.
  DetectionConfig c;
  c.detector = detector;
  c.min_neighbors = 3;
  c.min_face_px = 24;
  c.detect_width = 0;
  return c;
}

int matched_faces(FaceDetector& detector, int& total) {
  int matched = 0;
  total = 0;
  for (const char* xml : {"testing.xml", "training.xml"}) {
    for (const auto& labelled : read_dlib_boxes(xml)) {
      const cv::Mat image = load_image(kDlibFaces + labelled.file);
      const auto found = detector.detect(image);
      for (const auto& truth : labelled.faces) {
        ++total;
        for (const auto& d : found) {
          if (iou(d.box, truth) >= 0.3f) {
            ++matched;
            break;
          }
        }
      }
    }
  }
  return matched;
}

bool has_face_near(const std::vector<FaceDetection>& found, const BoxPx& truth) {
  for (const auto& d : found) {
    if (iou(d.box, truth) >= 0.3f) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("the Haar default cascade finds at least 40 of dlib's 43 labelled faces") {
  auto detector = make_face_detector(spec_settings("haar"));
  REQUIRE(detector.ok());
  int total = 0;
  const int matched = matched_faces(**detector, total);
  CHECK(total == 43);
  CHECK(matched >= 40);
}

TEST_CASE("dlib HOG finds at least 42 of the 43 faces and none on dogs.jpg") {
  auto detector = make_face_detector(spec_settings("dlib_hog"));
  REQUIRE(detector.ok());
  int total = 0;
  CHECK(matched_faces(**detector, total) >= 42);
  CHECK((*detector)->detect(load_image(kDlibFaces + "dogs.jpg")).empty());
}

TEST_CASE("faces are found where they are in astronaut, messi5 and Tom Cruise") {
  auto detector = make_face_detector(DetectionConfig{});  // the service default
  REQUIRE(detector.ok());
  const auto astronaut = (*detector)->detect(load_image(kAstronaut));
  CHECK(astronaut.size() == 1);
  CHECK(has_face_near(astronaut, BoxPx{178, 75, 90, 90}));
  const auto messi = (*detector)->detect(load_image(kOpencvData + "messi5.jpg"));
  CHECK(has_face_near(messi, BoxPx{244, 62, 85, 85}));
  const auto tom = (*detector)->detect(load_image(kDlibFaces + "Tom_Cruise_avp_2014_4.jpg"));
  CHECK(tom.size() == 1);
  // No face in a face-free image.
  CHECK((*detector)->detect(load_image(kOpencvData + "fruits.jpg")).empty());
}

TEST_CASE("the LBP cascade works and a missing cascade or model is a clear error") {
  auto lbp = make_face_detector(spec_settings("lbp"));
  REQUIRE(lbp.ok());
  CHECK(has_face_near((*lbp)->detect(load_image(kAstronaut)), BoxPx{178, 75, 90, 90}));

  DetectionConfig missing;
  missing.detector = "haar";
  missing.cascade_path = "/nonexistent/cascade.xml";
  auto error = make_face_detector(missing);
  REQUIRE(!error.ok());
  CHECK(error.error().code == ErrorCode::kNotFound);
  DetectionConfig yunet;
  yunet.yunet_model = "/nonexistent/yunet.onnx";
  CHECK(make_face_detector(yunet).error().code == ErrorCode::kNotFound);
  DetectionConfig unknown;
  unknown.detector = "magic";
  CHECK(make_face_detector(unknown).error().code == ErrorCode::kInvalidArgument);
}

TEST_CASE("empty frames give no faces") {
  auto detector = make_face_detector(DetectionConfig{});
  REQUIRE(detector.ok());
  CHECK((*detector)->detect(cv::Mat()).empty());
}

TEST_CASE("dlib HOG boxes are framed like the Haar cascade's, so crops and thresholds mean the same") {
  auto haar = make_face_detector(spec_settings("haar"));
  auto hog = make_face_detector(spec_settings("dlib_hog"));
  REQUIRE(haar.ok());
  REQUIRE(hog.ok());
  double width_ratio = 0, dx = 0, dy = 0;
  int pairs = 0;
  for (const char* xml : {"testing.xml", "training.xml"}) {
    for (const auto& labelled : read_dlib_boxes(xml)) {
      const cv::Mat image = load_image(kDlibFaces + labelled.file);
      const auto cascade = (*haar)->detect(image);
      for (const auto& h : (*hog)->detect(image)) {
        for (const auto& c : cascade) {
          if (iou(h.box, c.box) < 0.3f) continue;
          width_ratio += c.box.width / h.box.width;
          dx += (c.box.cx() - h.box.cx()) / h.box.width;
          dy += (c.box.cy() - h.box.cy()) / h.box.width;
          ++pairs;
        }
      }
    }
  }
  REQUIRE(pairs >= 40);
  INFO("pairs " << pairs << " width ratio " << width_ratio / pairs << " dx " << dx / pairs << " dy " << dy / pairs);
  CHECK(std::abs(width_ratio / pairs - 1.0) < 0.05);  // unframed HOG boxes: 1.16
  CHECK(std::abs(dx / pairs) < 0.03);
  CHECK(std::abs(dy / pairs) < 0.03);                 // unframed: -0.05
}

TEST_CASE("the HOG verifier confirms real faces and rejects the cascade's false positives") {
  DetectionConfig config;  // service default: Haar with HOG verification
  auto verifier = make_face_verifier(config);
  REQUIRE(verifier != nullptr);
  auto haar = make_face_detector(config);
  REQUIRE(haar.ok());
  // Every face Haar finds in astronaut and Tom Cruise is confirmed.
  for (const std::string& path : {kAstronaut, kDlibFaces + "Tom_Cruise_avp_2014_4.jpg"}) {
    const cv::Mat image = load_image(path);
    const auto found = (*haar)->detect(image);
    REQUIRE(!found.empty());
    for (const auto& d : found) CHECK(verifier->confirms(image, d.box));
  }
  // Haar fires on some of these face-free images; none of its boxes is confirmed.
  int cascade_boxes = 0;
  for (const std::string& path : face_free_images()) {
    const cv::Mat image = load_image(path);
    for (const auto& d : (*haar)->detect(image)) {
      ++cascade_boxes;
      INFO(path);
      CHECK(!verifier->confirms(image, d.box));
    }
  }
  CHECK(cascade_boxes >= 3);  // the old behaviour: these became faces
  DetectionConfig off = config;
  off.verify = "none";
  CHECK(make_face_verifier(off) == nullptr);
  DetectionConfig hog = config;
  hog.detector = "dlib_hog";
  CHECK(make_face_verifier(hog) == nullptr);  // HOG needs no second opinion of itself
}
