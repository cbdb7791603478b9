#pragma once
// Real test images at their Debian paths (perception.md §12). A missing package fails the test
// with the package to install: these tests must not pass silently without their data.
#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "nadine/vision/vision_config.h"
#include "nadine/vision/vision_types.h"

namespace nadine::vision::test {

inline const std::string kDlibFaces = "/usr/share/doc/libdlib19.1/examples/faces/";   // libdlib19.1
inline const std::string kOpencvData = "/usr/share/doc/opencv-doc/examples/data/";    // opencv-doc
inline const std::string kAstronaut = "/usr/lib/python3/dist-packages/skimage/data/astronaut.png";  // python3-skimage
inline const std::string kLandmarkModel = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";  // libdlib-data

inline std::string package_of(const std::string& path) {
  if (path.rfind(kDlibFaces, 0) == 0) return "libdlib19.1";
  if (path.rfind(kOpencvData, 0) == 0) return "opencv-doc";
  if (path.rfind("/usr/lib/python3/dist-packages/skimage/", 0) == 0) return "python3-skimage";
  if (path == kLandmarkModel) return "libdlib-data";
  return "?";
}

inline std::string require_path(const std::string& path) {
  if (!std::filesystem::exists(path)) FAIL(path + " is missing: install the Debian package " + package_of(path));
  return path;
}

inline cv::Mat load_image(const std::string& path) {
  require_path(path);
  cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  if (image.empty()) FAIL(path + " does not decode");
  return image;
}

// Debian sample images without a human face (photos, paintings, animals, textures), at the
// service's usual scale: a cascade's boxes on them are false positives.
inline std::vector<std::string> face_free_images() {
  const std::string skimage = "/usr/lib/python3/dist-packages/skimage/data/";
  return {kOpencvData + "fruits.jpg",       kOpencvData + "building.jpg",     kOpencvData + "home.jpg",
          kOpencvData + "stuff.jpg",        kOpencvData + "HappyFish.jpg",    kOpencvData + "aero1.jpg",
          kOpencvData + "box_in_scene.png", kOpencvData + "baboon.jpg",       kOpencvData + "butterfly.jpg",
          kOpencvData + "apple.jpg",        kOpencvData + "orange.jpg",       kOpencvData + "starry_night.jpg",
          kOpencvData + "smarties.png",     kOpencvData + "board.jpg",        kDlibFaces + "dogs.jpg",
          skimage + "chelsea.png",          skimage + "coffee.png",           skimage + "rocket.jpg",
          skimage + "motorcycle_left.png",  skimage + "hubble_deep_field.jpg"};
}

struct LabelledImage {
  std::string file;
  std::vector<BoxPx> faces;
};

// The boxes of dlib's imglab XML (testing.xml / training.xml): <image file='x'><box top left width height/>.
inline std::vector<LabelledImage> read_dlib_boxes(const std::string& xml_name) {
  const std::string path = require_path(kDlibFaces + xml_name);
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  std::vector<LabelledImage> out;
  const std::regex image_re("<image file='([^']+)'");
  const std::regex box_re("<box top='(-?\\d+)' left='(-?\\d+)' width='(\\d+)' height='(\\d+)'");
  auto begin = std::sregex_iterator(s.begin(), s.end(), image_re);
  std::vector<std::pair<std::size_t, std::string>> images;
  for (auto it = begin; it != std::sregex_iterator(); ++it) images.emplace_back(it->position(), (*it)[1]);
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::size_t from = images[i].first;
    const std::size_t to = i + 1 < images.size() ? images[i + 1].first : s.size();
    LabelledImage li;
    li.file = images[i].second;
    const std::string part = s.substr(from, to - from);
    for (auto it = std::sregex_iterator(part.begin(), part.end(), box_re); it != std::sregex_iterator(); ++it) {
      li.faces.push_back(BoxPx{std::stof((*it)[2]), std::stof((*it)[1]), std::stof((*it)[3]), std::stof((*it)[4])});
    }
    out.push_back(li);
  }
  return out;
}

// A config for tests: no persistence unless a dir is given, every stage enabled.
inline VisionConfig test_config(const std::string& gallery_dir = "") {
  VisionConfig c;
  c.identity.gallery_dir = gallery_dir;
  c.expression.landmark_model = kLandmarkModel;
  return c;
}

inline std::string fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("nadine_vision_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// Places `image` scaled by `scale` and rotated by `angle_deg` about its centre, shifted by (dx, dy),
// on a grey canvas of the given size; brightness adds `beta` to every pixel.
inline cv::Mat transformed(const cv::Mat& image, cv::Size canvas, double scale, double angle_deg, double dx, double dy,
                           double beta = 0) {
  cv::Mat m = cv::getRotationMatrix2D(cv::Point2f(image.cols / 2.0f, image.rows / 2.0f), angle_deg, scale);
  m.at<double>(0, 2) += dx + (canvas.width - image.cols) / 2.0;
  m.at<double>(1, 2) += dy + (canvas.height - image.rows) / 2.0;
  cv::Mat out;
  cv::warpAffine(image, out, m, canvas, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(110, 110, 110));
  if (beta != 0) out.convertTo(out, -1, 1.0, beta);
  return out;
}

}  // namespace nadine::vision::test
