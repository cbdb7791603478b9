#include "nadine/dashboard/face_crops.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>

namespace nadine::dashboard {

namespace {

// Vision reports a frame's faces a few frames after it arrived; keep enough to find it.
constexpr std::size_t kFramesKept = 8;
constexpr std::size_t kMaxCrops = 64;

cv::Mat decode(const std::string& encoding, int width, int height, const std::vector<std::uint8_t>& data) {
  if (encoding == "jpeg") {
    if (data.empty()) return {};
    try {
      return cv::imdecode(data, cv::IMREAD_COLOR);  // empty Mat for bytes that are not a JPEG
    } catch (const cv::Exception&) {
      return {};
    }
  }
  const std::size_t pixels = static_cast<std::size_t>(std::max(width, 0)) * static_cast<std::size_t>(std::max(height, 0));
  if (encoding == "bgr8" && pixels > 0 && data.size() == pixels * 3) {
    return cv::Mat(height, width, CV_8UC3, const_cast<std::uint8_t*>(data.data())).clone();
  }
  if (encoding == "gray8" && pixels > 0 && data.size() == pixels) {
    cv::Mat bgr;
    cv::cvtColor(cv::Mat(height, width, CV_8UC1, const_cast<std::uint8_t*>(data.data())), bgr, cv::COLOR_GRAY2BGR);
    return bgr;
  }
  return {};
}

}  // namespace

FaceCrops::FaceCrops(const Clock& clock, Nanos min_interval, int size_px)
    : clock_(clock), min_interval_(min_interval), size_px_(std::max(size_px, 16)) {}

void FaceCrops::on_frame(std::uint32_t camera_id, std::uint32_t seq, const std::string& encoding, int width, int height,
                         const std::vector<std::uint8_t>& data) {
  std::lock_guard lock(mutex_);
  auto& frames = frames_[camera_id];
  frames.push_back({seq, encoding, width, height, data});
  while (frames.size() > kFramesKept) frames.pop_front();
}

void FaceCrops::on_faces(std::uint32_t camera_id, std::uint32_t seq, const std::vector<FaceBox>& faces) {
  std::lock_guard lock(mutex_);
  const Nanos now = clock_.now();
  std::vector<const FaceBox*> due;
  for (const auto& f : faces) {
    if (f.user_id.empty() || f.width <= 0 || f.height <= 0) continue;
    const auto it = crops_.find(f.user_id);
    if (it == crops_.end() || now - it->second.made >= min_interval_) due.push_back(&f);
  }
  if (due.empty()) return;
  const auto cam = frames_.find(camera_id);
  if (cam == frames_.end()) return;
  const auto frame = std::find_if(cam->second.begin(), cam->second.end(), [&](const Frame& f) { return f.seq == seq; });
  if (frame == cam->second.end()) return;  // that frame is gone or never came: wait for the next report
  const cv::Mat image = decode(frame->encoding, frame->width, frame->height, frame->data);
  if (image.empty()) return;
  for (const FaceBox* f : due) {
    // A square around the face with some margin, so hair and chin show as in a portrait.
    const float side = std::max(f->width, f->height) * 1.3f;
    const float cx = f->x + f->width / 2, cy = f->y + f->height / 2;
    cv::Rect square(static_cast<int>(cx - side / 2), static_cast<int>(cy - side / 2), static_cast<int>(side),
                    static_cast<int>(side));
    square &= cv::Rect(0, 0, image.cols, image.rows);
    if (square.width < 8 || square.height < 8) continue;
    cv::Mat small;
    cv::resize(image(square), small, cv::Size(size_px_, size_px_), 0, 0, cv::INTER_AREA);
    std::vector<std::uint8_t> jpeg;
    if (!cv::imencode(".jpg", small, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85})) continue;
    crops_[f->user_id] = {std::string(jpeg.begin(), jpeg.end()), now};
  }
  while (crops_.size() > kMaxCrops) {  // bounded: the crop made longest ago goes
    auto oldest = std::min_element(crops_.begin(), crops_.end(),
                                   [](const auto& a, const auto& b) { return a.second.made < b.second.made; });
    crops_.erase(oldest);
  }
}

std::optional<std::string> FaceCrops::jpeg_of(const std::string& user_id) const {
  std::lock_guard lock(mutex_);
  const auto it = crops_.find(user_id);
  if (it == crops_.end()) return std::nullopt;
  return it->second.jpeg;
}

void FaceCrops::forget(const std::string& user_id) {
  std::lock_guard lock(mutex_);
  crops_.erase(user_id);
}

}  // namespace nadine::dashboard
