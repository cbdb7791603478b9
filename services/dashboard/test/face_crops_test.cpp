#include "nadine/dashboard/face_crops.h"

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>

using namespace nadine;
using namespace nadine::dashboard;

namespace {

// scikit-image's astronaut (python3-skimage), her face at about (170, 40)-(290, 180).
const char* kAstronaut = "/usr/lib/python3/dist-packages/skimage/data/astronaut.png";

std::vector<std::uint8_t> jpeg_of_file(const char* path) {
  const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  REQUIRE_FALSE(image.empty());
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", image, jpeg);
  return jpeg;
}

}  // namespace

TEST_CASE("a known person's face is cut from the frame vision reported it on") {
  if (!std::filesystem::exists(kAstronaut)) FAIL(std::string(kAstronaut) + " is missing: install python3-skimage");
  ManualClock clock;
  FaceCrops crops(clock, 1'000'000'000, 96);
  const auto frame = jpeg_of_file(kAstronaut);
  crops.on_frame(0, 41, "jpeg", 512, 512, frame);
  crops.on_frame(0, 42, "jpeg", 512, 512, frame);

  crops.on_faces(0, 42, {{"", 170, 40, 120, 140}});  // unknown: no crop
  CHECK_FALSE(crops.jpeg_of("").has_value());
  crops.on_faces(0, 99, {{"u-1", 170, 40, 120, 140}});  // a frame it never saw
  CHECK_FALSE(crops.jpeg_of("u-1").has_value());

  crops.on_faces(0, 42, {{"u-1", 170, 40, 120, 140}});
  const auto jpeg = crops.jpeg_of("u-1");
  REQUIRE(jpeg.has_value());
  const cv::Mat crop = cv::imdecode(std::vector<std::uint8_t>(jpeg->begin(), jpeg->end()), cv::IMREAD_COLOR);
  REQUIRE_FALSE(crop.empty());
  CHECK(crop.cols == 96);
  CHECK(crop.rows == 96);
  // Skin, not the white spacesuit or the background: the face's red channel dominates blue.
  const cv::Scalar mean = cv::mean(crop);
  CHECK(mean[2] > mean[0] + 20);

  // Refreshed at most once a second; forgotten on request.
  crops.on_frame(0, 43, "gray8", 2, 2, {0, 0, 0, 0});
  crops.on_faces(0, 43, {{"u-1", 0, 0, 2, 2}});
  CHECK(crops.jpeg_of("u-1") == jpeg);
  crops.forget("u-1");
  CHECK_FALSE(crops.jpeg_of("u-1").has_value());
}

TEST_CASE("broken frames and boxes make no crop and no crash") {
  ManualClock clock;
  FaceCrops crops(clock);
  crops.on_frame(0, 1, "jpeg", 640, 480, {1, 2, 3, 4});       // not a JPEG
  crops.on_frame(0, 2, "bgr8", 640, 480, {1, 2, 3});          // too short for its size
  crops.on_frame(0, 3, "jpeg", 512, 512, std::vector<std::uint8_t>());
  for (std::uint32_t seq : {1u, 2u, 3u}) crops.on_faces(0, seq, {{"u-2", 10, 10, 50, 50}});
  CHECK_FALSE(crops.jpeg_of("u-2").has_value());
  crops.on_frame(0, 4, "gray8", 64, 64, std::vector<std::uint8_t>(64 * 64, 128));
  crops.on_faces(0, 4, {{"u-2", 5000, 5000, 50, 50}, {"u-3", 0, 0, -5, 10}});  // outside, negative
  CHECK_FALSE(crops.jpeg_of("u-2").has_value());
  CHECK_FALSE(crops.jpeg_of("u-3").has_value());
}
