#include "nadine/video/video_source.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <thread>

#include "nadine/common/log.h"

namespace nadine::video {

const char* to_string(FrameEncoding encoding) {
  switch (encoding) {
    case FrameEncoding::kJpeg: return "jpeg";
    case FrameEncoding::kBgr8: return "bgr8";
    case FrameEncoding::kGray8: return "gray8";
  }
  return "?";
}

Result<FrameEncoding> parse_encoding(const std::string& text) {
  if (text == "jpeg") return FrameEncoding::kJpeg;
  if (text == "bgr8") return FrameEncoding::kBgr8;
  if (text == "gray8") return FrameEncoding::kGray8;
  return make_error(ErrorCode::kInvalidArgument, "unknown frame encoding '" + text + "' (jpeg, bgr8, gray8)");
}

Result<VideoFrame> encode_frame(const cv::Mat& image, FrameEncoding encoding, int jpeg_quality) {
  if (image.empty()) return make_error(ErrorCode::kInvalidArgument, "empty image");
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    return make_error(ErrorCode::kInvalidArgument, "image must be 8-bit grey or BGR");
  }
  if (jpeg_quality < 1 || jpeg_quality > 100) {
    return make_error(ErrorCode::kInvalidArgument, "jpeg quality must be in [1, 100]");
  }
  VideoFrame frame;
  frame.width = image.cols;
  frame.height = image.rows;
  frame.encoding = encoding;
  cv::Mat converted;
  switch (encoding) {
    case FrameEncoding::kJpeg: {
      if (!cv::imencode(".jpg", image, frame.data, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality})) {
        return make_error(ErrorCode::kInternal, "JPEG encoding failed");
      }
      return frame;
    }
    case FrameEncoding::kBgr8:
      if (image.channels() == 1) cv::cvtColor(image, converted, cv::COLOR_GRAY2BGR);
      else converted = image;
      break;
    case FrameEncoding::kGray8:
      if (image.channels() == 3) cv::cvtColor(image, converted, cv::COLOR_BGR2GRAY);
      else converted = image;
      break;
  }
  if (!converted.isContinuous()) converted = converted.clone();
  frame.data.assign(converted.data, converted.data + converted.total() * converted.elemSize());
  return frame;
}

Result<cv::Mat> decode_frame(const VideoFrame& frame) {
  if (frame.width <= 0 || frame.height <= 0) {
    return make_error(ErrorCode::kMalformed, "frame size " + std::to_string(frame.width) + "x" +
                                                 std::to_string(frame.height) + " is not positive");
  }
  const std::size_t pixels = static_cast<std::size_t>(frame.width) * static_cast<std::size_t>(frame.height);
  switch (frame.encoding) {
    case FrameEncoding::kJpeg: {
      if (frame.data.empty()) return make_error(ErrorCode::kMalformed, "empty JPEG payload");
      cv::Mat image = cv::imdecode(frame.data, cv::IMREAD_COLOR);
      if (image.empty()) return make_error(ErrorCode::kMalformed, "JPEG payload does not decode");
      if (image.cols != frame.width || image.rows != frame.height) {
        return make_error(ErrorCode::kMalformed, "JPEG is " + std::to_string(image.cols) + "x" +
                                                     std::to_string(image.rows) + ", header says " +
                                                     std::to_string(frame.width) + "x" + std::to_string(frame.height));
      }
      return image;
    }
    case FrameEncoding::kBgr8:
    case FrameEncoding::kGray8: {
      const int channels = frame.encoding == FrameEncoding::kBgr8 ? 3 : 1;
      if (frame.data.size() != pixels * static_cast<std::size_t>(channels)) {
        return make_error(ErrorCode::kMalformed, std::string(to_string(frame.encoding)) + " payload has " +
                                                     std::to_string(frame.data.size()) + " bytes, expected " +
                                                     std::to_string(pixels * static_cast<std::size_t>(channels)));
      }
      cv::Mat view(frame.height, frame.width, channels == 3 ? CV_8UC3 : CV_8UC1,
                   const_cast<std::uint8_t*>(frame.data.data()));
      return view.clone();
    }
  }
  return make_error(ErrorCode::kMalformed, "unknown encoding");
}

namespace {

// --- camera ---

class CameraSource final : public VideoSource {
 public:
  CameraSource(CameraSettings settings, const Clock& clock) : settings_(settings), clock_(clock) {}
  ~CameraSource() override { close(); }

  Status open() override {
    close();
    auto capture = std::make_unique<cv::VideoCapture>();
    bool opened = false;
    try {
      opened = capture->open(settings_.device_index, cv::CAP_V4L2);
    } catch (const cv::Exception& e) {
      return make_error(ErrorCode::kUnavailable, describe() + ": " + e.what());
    }
    if (!opened || !capture->isOpened()) {
      return make_error(ErrorCode::kUnavailable, describe() + " cannot be opened (missing or busy)");
    }
    if (settings_.mjpg) capture->set(cv::CAP_PROP_FOURCC, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'));
    capture->set(cv::CAP_PROP_FRAME_WIDTH, settings_.width);
    capture->set(cv::CAP_PROP_FRAME_HEIGHT, settings_.height);
    capture->set(cv::CAP_PROP_FPS, settings_.fps);
    capture_ = std::move(capture);
    failed_ = false;
    running_ = true;
    thread_ = std::thread([this] { capture_loop(); });
    return {};
  }

  void close() override {
    running_ = false;
    if (thread_.joinable()) thread_.join();
    capture_.reset();
    std::lock_guard lock(mutex_);
    latest_.release();
    has_new_ = false;
  }

  bool is_open() const override { return capture_ != nullptr; }

  Result<SourceRead> read() override {
    if (!capture_) return make_error(ErrorCode::kUnavailable, describe() + " is not open");
    std::lock_guard lock(mutex_);
    if (failed_) return make_error(ErrorCode::kUnavailable, describe() + " stopped delivering frames (unplugged?)");
    SourceRead out;
    if (!has_new_) return out;
    out.kind = SourceRead::Kind::kFrame;
    out.image = latest_;  // the capture thread writes into a fresh Mat each time, so sharing is safe
    out.grab_stamp = latest_stamp_;
    has_new_ = false;
    return out;
  }

  bool rewind() override { return false; }
  double native_fps() const override { return 0.0; }
  std::string describe() const override { return "camera /dev/video" + std::to_string(settings_.device_index); }

 private:
  void capture_loop() {
    int consecutive_failures = 0;
    while (running_) {
      cv::Mat image;
      bool ok = false;
      try {
        ok = capture_->grab();
        const Nanos stamp = clock_.now();
        if (ok) ok = capture_->retrieve(image) && !image.empty();
        if (ok) {
          std::lock_guard lock(mutex_);
          latest_ = image;
          latest_stamp_ = stamp;
          has_new_ = true;
        }
      } catch (const cv::Exception&) {
        ok = false;
      }
      if (ok) {
        consecutive_failures = 0;
        continue;
      }
      // A few failed grabs in a row mean the device went away; one can be a driver hiccup.
      if (++consecutive_failures >= 10) {
        std::lock_guard lock(mutex_);
        failed_ = true;
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  CameraSettings settings_;
  const Clock& clock_;
  std::unique_ptr<cv::VideoCapture> capture_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::mutex mutex_;
  cv::Mat latest_;
  Nanos latest_stamp_ = 0;
  bool has_new_ = false;
  bool failed_ = false;
};

// --- file ---

class FileSource final : public VideoSource {
 public:
  explicit FileSource(std::filesystem::path path) : path_(std::move(path)) {}

  Status open() override {
    close();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path_, ec)) {
      return make_error(ErrorCode::kNotFound, "video file " + path_.string() + " does not exist");
    }
    try {
      if (!capture_.open(path_.string()) || !capture_.isOpened()) {
        return make_error(ErrorCode::kMalformed, "video file " + path_.string() + " cannot be decoded");
      }
    } catch (const cv::Exception& e) {
      return make_error(ErrorCode::kMalformed, "video file " + path_.string() + ": " + e.what());
    }
    fps_ = capture_.get(cv::CAP_PROP_FPS);
    if (!(fps_ > 0.0 && fps_ < 1000.0)) fps_ = 0.0;
    return {};
  }
  void close() override { capture_.release(); }
  bool is_open() const override { return capture_.isOpened(); }

  Result<SourceRead> read() override {
    if (!capture_.isOpened()) return make_error(ErrorCode::kUnavailable, describe() + " is not open");
    SourceRead out;
    try {
      if (!capture_.read(out.image) || out.image.empty()) {
        out.kind = SourceRead::Kind::kEnd;
        out.image.release();
        return out;
      }
    } catch (const cv::Exception& e) {
      return make_error(ErrorCode::kMalformed, describe() + ": " + e.what());
    }
    out.kind = SourceRead::Kind::kFrame;
    return out;
  }

  bool rewind() override { return open().ok(); }  // reopening is reliable for every codec, seeking is not
  double native_fps() const override { return fps_; }
  std::string describe() const override { return "video file " + path_.string(); }

 private:
  std::filesystem::path path_;
  cv::VideoCapture capture_;
  double fps_ = 0.0;
};

// --- folder ---

bool is_image_file(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  static const char* kExtensions[] = {".jpg", ".jpeg", ".png", ".bmp", ".ppm", ".pgm", ".tif", ".tiff", ".webp"};
  return std::any_of(std::begin(kExtensions), std::end(kExtensions), [&](const char* e) { return ext == e; });
}

class FolderSource final : public VideoSource {
 public:
  explicit FolderSource(std::filesystem::path folder) : folder_(std::move(folder)) {}

  Status open() override {
    files_.clear();
    next_ = 0;
    std::error_code ec;
    if (!std::filesystem::is_directory(folder_, ec)) {
      return make_error(ErrorCode::kNotFound, "image folder " + folder_.string() + " does not exist");
    }
    for (const auto& entry : std::filesystem::directory_iterator(folder_, ec)) {
      if (entry.is_regular_file() && is_image_file(entry.path())) files_.push_back(entry.path());
    }
    if (ec) return make_error(ErrorCode::kIo, "cannot list " + folder_.string() + ": " + ec.message());
    std::sort(files_.begin(), files_.end());
    if (files_.empty()) return make_error(ErrorCode::kNotFound, "image folder " + folder_.string() + " has no images");
    open_ = true;
    return {};
  }
  void close() override { open_ = false; }
  bool is_open() const override { return open_; }

  Result<SourceRead> read() override {
    if (!open_) return make_error(ErrorCode::kUnavailable, describe() + " is not open");
    SourceRead out;
    if (next_ >= files_.size()) {
      out.kind = SourceRead::Kind::kEnd;
      return out;
    }
    const auto& file = files_[next_++];
    out.image = cv::imread(file.string(), cv::IMREAD_COLOR);
    if (out.image.empty()) return make_error(ErrorCode::kMalformed, "image " + file.string() + " does not decode");
    out.kind = SourceRead::Kind::kFrame;
    return out;
  }

  bool rewind() override {
    next_ = 0;
    return open_;
  }
  double native_fps() const override { return 0.0; }
  std::string describe() const override { return "image folder " + folder_.string(); }

 private:
  std::filesystem::path folder_;
  std::vector<std::filesystem::path> files_;
  std::size_t next_ = 0;
  bool open_ = false;
};

// Standard base64 (RFC 4648), as `nadine spy record` writes byte sequences; '=' and anything
// outside the alphabet are skipped.
std::vector<std::uint8_t> decode_base64(const std::string& text) {
  static const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<std::uint8_t> out;
  out.reserve(text.size() / 4 * 3);
  unsigned value = 0;
  int bits = -8;
  for (const char c : text) {
    const auto pos = alphabet.find(c);
    if (pos == std::string::npos) continue;
    value = (value << 6) | static_cast<unsigned>(pos);
    bits += 6;
    if (bits >= 0) {
      out.push_back(static_cast<std::uint8_t>((value >> bits) & 0xFF));
      bits -= 8;
    }
  }
  return out;
}

// The sensor/video_frame samples of a `nadine spy record --video` file (JSON lines: a header with
// "nadine_recording", then {t_ns, topic, sample}), handed out at their recorded spacing on the
// clock: frame k is due at open time + (t_k - t_0). Frames of the first camera seen only.
class ReplaySource final : public VideoSource {
 public:
  ReplaySource(std::filesystem::path path, const Clock& clock, bool paced)
      : path_(std::move(path)), clock_(clock), paced_(paced) {}

  Status open() override {
    frames_.clear();
    std::ifstream in(path_);
    if (!in) return make_error(ErrorCode::kNotFound, "recording " + path_.string() + " does not exist");
    std::string line;
    int number = 0;
    std::optional<std::int64_t> camera;
    while (std::getline(in, line)) {
      ++number;
      if (line.empty()) continue;
      const std::string where = path_.string() + ":" + std::to_string(number);
      nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_discarded() || !j.is_object()) return make_error(ErrorCode::kMalformed, where + ": not JSON");
      if (number == 1) {
        if (!j.contains("nadine_recording")) return make_error(ErrorCode::kMalformed, where + ": not a nadine recording");
        continue;
      }
      if (j.value("topic", std::string()) != "sensor/video_frame") continue;
      const auto& sample = j["sample"];
      if (!j.contains("t_ns") || !j["t_ns"].is_number_integer() || !sample.is_object() || !sample.contains("data") ||
          !sample["data"].is_string()) {
        return make_error(ErrorCode::kMalformed, where + ": a video frame needs t_ns and sample.data");
      }
      const std::int64_t cam = sample.value("camera_id", 0);
      if (!camera) camera = cam;
      if (cam != *camera) continue;
      Frame f;
      f.t_ns = j["t_ns"].get<Nanos>();
      f.encoding = sample.value("encoding", std::string("jpeg"));
      f.width = sample.value("width", 0);
      f.height = sample.value("height", 0);
      f.data = decode_base64(sample["data"].get<std::string>());
      frames_.push_back(std::move(f));
    }
    if (frames_.empty()) {
      return make_error(ErrorCode::kNotFound,
                        "recording " + path_.string() + " has no sensor/video_frame samples (record with --video)");
    }
    std::stable_sort(frames_.begin(), frames_.end(), [](const Frame& a, const Frame& b) { return a.t_ns < b.t_ns; });
    open_ = true;
    rewind();
    return {};
  }
  void close() override { open_ = false; }
  bool is_open() const override { return open_; }

  Result<SourceRead> read() override {
    if (!open_) return make_error(ErrorCode::kUnavailable, describe() + " is not open");
    SourceRead out;
    if (next_ >= frames_.size()) {
      out.kind = SourceRead::Kind::kEnd;
      return out;
    }
    const Frame& f = frames_[next_];
    const Nanos due = start_ + (f.t_ns - frames_.front().t_ns);
    if (paced_ && clock_.now() < due) return out;  // kNotReady until its recorded time
    ++next_;
    VideoFrame wire;
    wire.width = f.width;
    wire.height = f.height;
    auto encoding = parse_encoding(f.encoding);
    if (!encoding) return encoding.error();
    wire.encoding = *encoding;
    wire.data = f.data;
    auto image = decode_frame(wire);
    if (!image) return make_error(ErrorCode::kMalformed, describe() + " frame " + std::to_string(next_ - 1) + ": " +
                                                             image.error().describe());
    out.image = image->channels() == 1 ? cv::Mat() : *image;
    if (image->channels() == 1) cv::cvtColor(*image, out.image, cv::COLOR_GRAY2BGR);
    out.kind = SourceRead::Kind::kFrame;
    out.grab_stamp = paced_ ? std::max(due, Nanos{1}) : 0;
    return out;
  }

  bool rewind() override {
    next_ = 0;
    start_ = clock_.now();
    return open_;
  }
  double native_fps() const override { return 0.0; }  // its own timing
  std::string describe() const override { return "recording " + path_.string(); }
  std::size_t frame_count() const { return frames_.size(); }

 private:
  struct Frame {
    Nanos t_ns = 0;
    std::string encoding;
    int width = 0, height = 0;
    std::vector<std::uint8_t> data;
  };
  std::filesystem::path path_;
  const Clock& clock_;
  bool paced_;
  std::vector<Frame> frames_;
  std::size_t next_ = 0;
  Nanos start_ = 0;
  bool open_ = false;
};

}  // namespace

std::unique_ptr<VideoSource> make_replay_source(const std::filesystem::path& recording, const Clock& clock,
                                                bool paced) {
  return std::make_unique<ReplaySource>(recording, clock, paced);
}

std::unique_ptr<VideoSource> make_camera_source(const CameraSettings& settings, const Clock& clock) {
  return std::make_unique<CameraSource>(settings, clock);
}
std::unique_ptr<VideoSource> make_file_source(const std::filesystem::path& path) {
  return std::make_unique<FileSource>(path);
}
std::unique_ptr<VideoSource> make_folder_source(const std::filesystem::path& folder) {
  return std::make_unique<FolderSource>(folder);
}

VideoFeedConfig read_video_feed_config(ConfigNode node) {
  VideoFeedConfig c;
  node.get("camera_id", c.camera_id, 0, 65535);
  node.get_choice("source", c.source, {"camera", "file", "folder", "replay"});
  node.get("path", c.path);
  if (c.source != "camera" && c.path.empty()) node.fail("path", "is required for source " + c.source);
  node.get("device", c.camera.device_index, 0, 63);
  node.get("width", c.camera.width, 16, 8192);
  node.get("height", c.camera.height, 16, 8192);
  node.get("camera_fps", c.camera.fps, 1, 240);
  node.get("mjpg", c.camera.mjpg);
  node.get("fps", c.fps, 0, 240);
  node.get("as_fast_as_consumed", c.as_fast_as_consumed);
  node.get("loop", c.loop);
  std::string encoding = to_string(c.encoding);
  node.get_choice("encoding", encoding, {"jpeg", "bgr8", "gray8"});
  c.encoding = parse_encoding(encoding).value();
  node.get("jpeg_quality", c.jpeg_quality, 1, 100);
  node.get("resize_width", c.resize_width, 0, 8192);
  int retry_ms = static_cast<int>(c.retry_interval / kNanosPerMilli);
  node.get("retry_ms", retry_ms, 10, 600000);
  c.retry_interval = millis(retry_ms);
  node.finish();
  return c;
}

Result<std::unique_ptr<VideoSource>> make_source(const VideoFeedConfig& config, const Clock& clock) {
  if (config.source == "camera") return make_camera_source(config.camera, clock);
  if (config.source == "file") return make_file_source(config.path);
  if (config.source == "folder") return make_folder_source(config.path);
  if (config.source == "replay") return make_replay_source(config.path, clock, !config.as_fast_as_consumed);
  return make_error(ErrorCode::kInvalidArgument, "unknown video source '" + config.source + "'");
}

VideoFeed::VideoFeed(VideoFeedConfig config, std::unique_ptr<VideoSource> source, const Clock& clock)
    : config_(std::move(config)), source_(std::move(source)), clock_(clock) {
  next_due_ = clock_.now();
  next_open_attempt_ = next_due_;
}

double VideoFeed::output_fps() const {
  if (config_.fps > 0.0) return config_.fps;
  if (source_->native_fps() > 0.0) return source_->native_fps();
  return config_.source == "folder" ? 10.0 : 0.0;  // 0: whatever the camera delivers
}

Result<VideoFeed::Poll> VideoFeed::poll() {
  Poll result;
  if (ended_) {
    result.ended = true;
    return result;
  }
  const Nanos now = clock_.now();
  if (!source_->is_open()) {
    if (now < next_open_attempt_) return result;
    if (auto opened = source_->open(); !opened) {
      ++open_failures_;
      next_open_attempt_ = now + config_.retry_interval;
      return opened.error();
    }
    next_due_ = now;
  }
  const double fps = output_fps();
  const bool paced = !config_.as_fast_as_consumed && fps > 0.0;
  if (paced && now < next_due_) return result;

  auto read = source_->read();
  if (!read) {
    ++read_failures_;
    if (read.error().code == ErrorCode::kUnavailable) {
      // A device that went away: drop it and reopen after the retry interval.
      source_->close();
      next_open_attempt_ = now + config_.retry_interval;
    }
    return read.error();
  }
  if (read->kind == SourceRead::Kind::kEnd) {
    if (config_.loop && source_->rewind()) {
      read = source_->read();
      if (!read) return read.error();
    }
    if (read->kind != SourceRead::Kind::kFrame) {
      ended_ = true;
      result.ended = true;
      return result;
    }
  }
  if (read->kind == SourceRead::Kind::kNotReady) return result;

  cv::Mat image = read->image;
  if (config_.resize_width > 0 && image.cols != config_.resize_width) {
    const double scale = static_cast<double>(config_.resize_width) / image.cols;
    cv::resize(image, image, cv::Size(config_.resize_width, std::max(1, static_cast<int>(image.rows * scale + 0.5))),
               0, 0, cv::INTER_AREA);
  }
  auto encoded = encode_frame(image, config_.encoding, config_.jpeg_quality);
  if (!encoded) return encoded.error();
  VideoFrame frame = std::move(encoded.value());
  frame.camera_id = config_.camera_id;
  frame.seq = seq_++;
  frame.stamp = read->grab_stamp != 0 ? read->grab_stamp : now;
  if (paced) {
    const Nanos period = static_cast<Nanos>(1e9 / fps);
    // Keep a steady cadence, but never try to catch up a backlog after a stall.
    next_due_ = std::max(next_due_ + period, now);
    if (next_due_ == now) next_due_ = now + period;
  }
  result.frame = std::move(frame);
  return result;
}

}  // namespace nadine::video
