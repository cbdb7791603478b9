#include "nadine/vision/face_gallery.h"

#include <opencv2/face.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect/face.hpp>
#include <opencv2/core/version.hpp>

#include <algorithm>
#include <cfloat>
#include <filesystem>

#include "nadine/common/log.h"

namespace nadine::vision {

namespace fs = std::filesystem;

class FaceGallery::Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string name() const = 0;
  // Written with every gallery and checked on load: samples of another model are never mixed in.
  virtual std::string version() const = 0;
  virtual Result<cv::Mat> prepare(const cv::Mat& frame, const FaceDetection& detection) const = 0;
  virtual void train(const std::vector<cv::Mat>& crops, const std::vector<int>& labels) = 0;
  virtual void add(const std::vector<cv::Mat>& crops, const std::vector<int>& labels) = 0;
  // Nearest label and its score; nullopt when nothing is trained.
  virtual std::optional<std::pair<int, double>> nearest(const cv::Mat& crop) const = 0;
  virtual bool lower_is_closer() const = 0;
  virtual double default_threshold() const = 0;
  virtual double default_uncertain() const = 0;
};

namespace {

constexpr int kLbphSize = 100;

// The part of the frame under the box, clamped; an error when less than half of it is inside.
Result<cv::Mat> crop_box(const cv::Mat& frame, const BoxPx& box) {
  const cv::Rect want(static_cast<int>(std::lround(box.x)), static_cast<int>(std::lround(box.y)),
                      static_cast<int>(std::lround(box.width)), static_cast<int>(std::lround(box.height)));
  const cv::Rect inside = want & cv::Rect(0, 0, frame.cols, frame.rows);
  if (want.area() <= 0 || inside.area() * 2 < want.area()) {
    return make_error(ErrorCode::kInvalidArgument, "face box is outside the frame");
  }
  return frame(inside);
}

class LbphBackend final : public FaceGallery::Backend {
 public:
  LbphBackend() { reset(); }
  std::string name() const override { return "lbph"; }
  std::string version() const override {
    return std::string("opencv-") + CV_VERSION + " LBPH r1 n8 g8x8 " + std::to_string(kLbphSize) + "px eq";
  }

  Result<cv::Mat> prepare(const cv::Mat& frame, const FaceDetection& detection) const override {
    auto crop = crop_box(frame, detection.box);
    if (!crop) return crop.error();
    cv::Mat gray;
    if (crop->channels() == 3) cv::cvtColor(*crop, gray, cv::COLOR_BGR2GRAY);
    else gray = crop->clone();
    cv::resize(gray, gray, cv::Size(kLbphSize, kLbphSize), 0, 0, cv::INTER_AREA);
    cv::equalizeHist(gray, gray);
    return gray;
  }

  void train(const std::vector<cv::Mat>& crops, const std::vector<int>& labels) override {
    reset();
    if (!crops.empty()) {
      model_->train(crops, labels);
      trained_ = true;
    }
  }
  void add(const std::vector<cv::Mat>& crops, const std::vector<int>& labels) override {
    if (crops.empty()) return;
    if (!trained_) return train(crops, labels);
    model_->update(crops, labels);
  }
  std::optional<std::pair<int, double>> nearest(const cv::Mat& crop) const override {
    if (!trained_) return std::nullopt;
    int label = -1;
    double distance = 0;
    model_->predict(crop, label, distance);
    if (label < 0) return std::nullopt;
    return std::make_pair(label, distance);
  }
  bool lower_is_closer() const override { return true; }
  // Calibrated on Debian's sample faces (test/face_gallery_test.cpp prints genuine/impostor ranges).
  double default_threshold() const override { return 85.0; }
  double default_uncertain() const override { return 95.0; }

 private:
  void reset() {
    // Threshold DBL_MAX: always report the nearest label; the gallery applies its own open-set rule.
    model_ = cv::face::LBPHFaceRecognizer::create(1, 8, 8, 8, DBL_MAX);
    trained_ = false;
  }
  cv::Ptr<cv::face::LBPHFaceRecognizer> model_;
  bool trained_ = false;
};

class SFaceBackend final : public FaceGallery::Backend {
 public:
  explicit SFaceBackend(std::string model_path) : model_path_(std::move(model_path)) {}
  Status load() {
    try {
      net_ = cv::FaceRecognizerSF::create(model_path_, "");
    } catch (const cv::Exception& e) {
      return make_error(ErrorCode::kMalformed, "SFace model " + model_path_ + ": " + e.what());
    }
    if (!net_) return make_error(ErrorCode::kMalformed, "SFace model " + model_path_ + " did not load");
    return {};
  }
  std::string name() const override { return "sface"; }
  std::string version() const override {
    return std::string("opencv-") + CV_VERSION + " SFace " + fs::path(model_path_).filename().string();
  }

  Result<cv::Mat> prepare(const cv::Mat& frame, const FaceDetection& detection) const override {
    if (!detection.yunet_row) {
      return make_error(ErrorCode::kInvalidArgument, "SFace needs YuNet landmarks (set detection.yunet_model)");
    }
    cv::Mat bgr = frame;
    if (bgr.channels() == 1) cv::cvtColor(bgr, bgr, cv::COLOR_GRAY2BGR);
    cv::Mat aligned;
    try {
      net_->alignCrop(bgr, *detection.yunet_row, aligned);
    } catch (const cv::Exception& e) {
      return make_error(ErrorCode::kInvalidArgument, std::string("alignCrop: ") + e.what());
    }
    return aligned;
  }
  void train(const std::vector<cv::Mat>& crops, const std::vector<int>& labels) override {
    features_.clear();
    add(crops, labels);
  }
  void add(const std::vector<cv::Mat>& crops, const std::vector<int>& labels) override {
    for (std::size_t i = 0; i < crops.size(); ++i) features_.emplace_back(labels[i], feature(crops[i]));
  }
  std::optional<std::pair<int, double>> nearest(const cv::Mat& crop) const override {
    if (features_.empty()) return std::nullopt;
    const cv::Mat f = feature(crop);
    std::pair<int, double> best{-1, -2.0};
    for (const auto& [label, g] : features_) {
      const double cosine = net_->match(f, g, cv::FaceRecognizerSF::FR_COSINE);
      if (cosine > best.second) best = {label, cosine};
    }
    return best;
  }
  bool lower_is_closer() const override { return false; }
  // OpenCV's samples/dnn/face_detect.cpp: same person at cosine >= 0.363; perception.md §5.4 band.
  double default_threshold() const override { return 0.363; }
  double default_uncertain() const override { return 0.30; }

 private:
  cv::Mat feature(const cv::Mat& aligned) const {
    cv::Mat f;
    net_->feature(aligned, f);
    return f.clone();
  }
  std::string model_path_;
  cv::Ptr<cv::FaceRecognizerSF> net_;
  std::vector<std::pair<int, cv::Mat>> features_;
};

bool valid_user_id(const std::string& id) {
  if (id.size() < 3 || id.size() > 11 || id.rfind("u-", 0) != 0) return false;
  return std::all_of(id.begin() + 2, id.end(), [](unsigned char c) { return std::isdigit(c); });
}

}  // namespace

Result<std::unique_ptr<FaceGallery>> FaceGallery::create(const IdentityConfig& config) {
  std::unique_ptr<Backend> backend;
  if (config.recognizer == "lbph") {
    backend = std::make_unique<LbphBackend>();
  } else if (config.recognizer == "sface") {
    std::error_code ec;
    if (config.sface_model.empty() || !fs::is_regular_file(config.sface_model, ec)) {
      return make_error(ErrorCode::kNotFound, "SFace model '" + config.sface_model + "' does not exist");
    }
    auto sface = std::make_unique<SFaceBackend>(config.sface_model);
    if (auto loaded = sface->load(); !loaded) return loaded.error();
    backend = std::move(sface);
  } else {
    return make_error(ErrorCode::kInvalidArgument, "unknown recognizer '" + config.recognizer + "'");
  }
  std::unique_ptr<FaceGallery> gallery(new FaceGallery(config, std::move(backend)));
  if (auto loaded = gallery->load(); !loaded) return loaded.error();
  return gallery;
}

FaceGallery::FaceGallery(IdentityConfig config, std::unique_ptr<Backend> backend)
    : config_(std::move(config)), backend_(std::move(backend)) {
  if (config_.threshold <= 0) config_.threshold = backend_->default_threshold();
  if (config_.uncertain_threshold <= 0) config_.uncertain_threshold = backend_->default_uncertain();
  if (!config_.gallery_dir.empty()) dir_ = (fs::path(config_.gallery_dir) / backend_->name()).string();
}

FaceGallery::~FaceGallery() = default;

const std::string& FaceGallery::recognizer_name() const {
  static const std::string lbph = "lbph", sface = "sface";
  return backend_->name() == "lbph" ? lbph : sface;
}
double FaceGallery::threshold() const { return config_.threshold; }
double FaceGallery::uncertain_threshold() const { return config_.uncertain_threshold; }
bool FaceGallery::lower_is_closer() const { return backend_->lower_is_closer(); }

Result<cv::Mat> FaceGallery::prepare(const cv::Mat& frame_bgr, const FaceDetection& detection) const {
  if (frame_bgr.empty()) return make_error(ErrorCode::kInvalidArgument, "empty frame");
  return backend_->prepare(frame_bgr, detection);
}

GalleryMatch FaceGallery::identify(const cv::Mat& prepared) const {
  GalleryMatch match;
  auto nearest = backend_->nearest(prepared);
  if (!nearest) return match;
  for (const auto& [id, user] : users_) {
    if (user.label == nearest->first) match.user_id = id;
  }
  if (match.user_id.empty()) return match;
  match.score = nearest->second;
  const double t = config_.threshold;
  if (backend_->lower_is_closer()) {
    match.known = match.score <= t;
    match.uncertain = !match.known && match.score <= config_.uncertain_threshold;
    match.confidence = static_cast<float>(std::clamp(1.0 - 0.5 * match.score / t, 0.0, 1.0));
  } else {
    match.known = match.score >= t;
    match.uncertain = !match.known && match.score >= config_.uncertain_threshold;
    match.confidence = static_cast<float>(match.score >= t ? 0.5 + 0.5 * (match.score - t) / (1.0 - t)
                                                           : std::max(0.0, 0.5 * match.score / t));
  }
  return match;
}

Result<std::string> FaceGallery::enrol(const std::vector<cv::Mat>& prepared) {
  if (prepared.empty()) return make_error(ErrorCode::kInvalidArgument, "no crops to enrol");
  if (next_user_number_ > 99'999'999) return make_error(ErrorCode::kInternal, "user id space exhausted");
  const std::string id = "u-" + std::to_string(next_user_number_++);
  User& user = users_[id];
  user.label = next_label_++;
  std::vector<cv::Mat> crops;
  std::vector<int> labels;
  for (const auto& crop : prepared) {
    if (static_cast<int>(user.samples.size()) >= config_.samples_per_user) break;
    Sample sample{crop.clone(), ""};
    if (auto written = write_sample(id, user, sample); !written) return written.error();
    user.samples.push_back(sample);
    crops.push_back(sample.crop);
    labels.push_back(user.label);
  }
  backend_->add(crops, labels);
  if (auto saved = save_index(); !saved) return saved.error();
  return id;
}

Status FaceGallery::add_sample(const std::string& user_id, const cv::Mat& prepared) {
  auto it = users_.find(user_id);
  if (it == users_.end()) return make_error(ErrorCode::kNotFound, "no user " + user_id);
  User& user = it->second;
  Sample sample{prepared.clone(), ""};
  if (auto written = write_sample(user_id, user, sample); !written) return written;
  if (static_cast<int>(user.samples.size()) < config_.samples_per_user) {
    user.samples.push_back(sample);
    backend_->add({sample.crop}, {user.label});
  } else {
    // Replace the oldest refresh sample; index 0 is the enrolment anchor and stays.
    const std::size_t victim = user.samples.size() > 1 ? 1 : 0;
    if (!dir_.empty()) {
      std::error_code ec;
      fs::remove(fs::path(dir_) / user.samples[victim].file, ec);
    }
    user.samples.erase(user.samples.begin() + static_cast<long>(victim));
    user.samples.push_back(sample);
    retrain();  // LBPH cannot remove single samples
  }
  return save_index();
}

Status FaceGallery::forget(const std::string& user_id) {
  auto it = users_.find(user_id);
  if (it == users_.end()) return make_error(ErrorCode::kNotFound, "no user " + user_id);
  if (!dir_.empty()) {
    std::error_code ec;
    fs::remove_all(fs::path(dir_) / user_id, ec);
    if (ec) return make_error(ErrorCode::kIo, "cannot delete the crops of " + user_id + ": " + ec.message());
  }
  users_.erase(it);
  retrain();
  return save_index();
}

Status FaceGallery::set_name(const std::string& user_id, const std::string& name) {
  auto it = users_.find(user_id);
  if (it == users_.end()) return make_error(ErrorCode::kNotFound, "no user " + user_id);
  it->second.name = name;
  return save_index();
}

bool FaceGallery::has_user(const std::string& user_id) const { return users_.count(user_id) > 0; }
std::string FaceGallery::name_of(const std::string& user_id) const {
  auto it = users_.find(user_id);
  return it == users_.end() ? std::string() : it->second.name;
}
std::vector<std::string> FaceGallery::users() const {
  std::vector<std::string> out;
  for (const auto& [id, user] : users_) out.push_back(id);
  return out;
}
std::size_t FaceGallery::sample_count(const std::string& user_id) const {
  auto it = users_.find(user_id);
  return it == users_.end() ? 0 : it->second.samples.size();
}

void FaceGallery::retrain() {
  std::vector<cv::Mat> crops;
  std::vector<int> labels;
  for (const auto& [id, user] : users_) {
    for (const auto& s : user.samples) {
      crops.push_back(s.crop);
      labels.push_back(user.label);
    }
  }
  backend_->train(crops, labels);
}

Status FaceGallery::write_sample(const std::string& user_id, User& user, Sample& sample) {
  if (dir_.empty()) return {};
  const fs::path user_dir = fs::path(dir_) / user_id;
  std::error_code ec;
  fs::create_directories(user_dir, ec);
  if (ec) return make_error(ErrorCode::kIo, "cannot create " + user_dir.string() + ": " + ec.message());
  sample.file = user_id + "/" + std::to_string(user.next_sample++) + ".png";
  if (!cv::imwrite((fs::path(dir_) / sample.file).string(), sample.crop)) {
    return make_error(ErrorCode::kIo, "cannot write " + (fs::path(dir_) / sample.file).string());
  }
  return {};
}

Status FaceGallery::save_index() const {
  if (dir_.empty()) return {};
  std::error_code ec;
  fs::create_directories(dir_, ec);
  const fs::path index = fs::path(dir_) / "gallery.yml";
  const fs::path tmp = fs::path(dir_) / "gallery.yml.tmp";
  try {
    cv::FileStorage out(tmp.string(), cv::FileStorage::WRITE);
    if (!out.isOpened()) return make_error(ErrorCode::kIo, "cannot write " + tmp.string());
    out << "recognizer" << backend_->name();
    out << "version" << backend_->version();
    out << "next_user_number" << static_cast<double>(next_user_number_);
    out << "next_label" << next_label_;
    out << "users" << "[";
    for (const auto& [id, user] : users_) {
      out << "{" << "id" << id << "name" << user.name << "label" << user.label << "next_sample"
          << static_cast<double>(user.next_sample) << "samples" << "[";
      for (const auto& s : user.samples) out << s.file;
      out << "]" << "}";
    }
    out << "]";
    out.release();
  } catch (const cv::Exception& e) {
    return make_error(ErrorCode::kIo, "cannot write " + tmp.string() + ": " + e.what());
  }
  fs::rename(tmp, index, ec);  // atomic: a crash leaves the old index or the new one
  if (ec) return make_error(ErrorCode::kIo, "cannot replace " + index.string() + ": " + ec.message());
  return {};
}

Status FaceGallery::load() {
  if (dir_.empty()) return {};
  const fs::path index = fs::path(dir_) / "gallery.yml";
  std::error_code ec;
  if (!fs::exists(index, ec)) return {};
  try {
    cv::FileStorage in(index.string(), cv::FileStorage::READ);
    if (!in.isOpened()) return make_error(ErrorCode::kIo, "cannot read " + index.string());
    const std::string recognizer = static_cast<std::string>(in["recognizer"]);
    const std::string version = static_cast<std::string>(in["version"]);
    if (recognizer != backend_->name() || version != backend_->version()) {
      return make_error(ErrorCode::kMalformed, index.string() + " was made by '" + version + "', this is '" +
                                                   backend_->version() + "': move it away to start a new gallery");
    }
    next_user_number_ = static_cast<std::uint64_t>(static_cast<double>(in["next_user_number"]));
    next_label_ = static_cast<int>(in["next_label"]);
    for (const auto& node : in["users"]) {
      const std::string id = static_cast<std::string>(node["id"]);
      if (!valid_user_id(id)) return make_error(ErrorCode::kMalformed, index.string() + ": bad user id '" + id + "'");
      User user;
      user.name = static_cast<std::string>(node["name"]);
      user.label = static_cast<int>(node["label"]);
      user.next_sample = static_cast<std::uint64_t>(static_cast<double>(node["next_sample"]));
      for (const auto& file_node : node["samples"]) {
        Sample s;
        s.file = static_cast<std::string>(file_node);
        s.crop = cv::imread((fs::path(dir_) / s.file).string(), cv::IMREAD_UNCHANGED);
        if (s.crop.empty()) {
          log::warn("vision gallery: sample {} of {} is missing, skipped", s.file, id);
          continue;
        }
        user.samples.push_back(std::move(s));
      }
      if (user.samples.empty()) {
        log::warn("vision gallery: user {} has no readable samples, dropped", id);
        continue;
      }
      next_label_ = std::max(next_label_, user.label + 1);
      users_[id] = std::move(user);
    }
  } catch (const cv::Exception& e) {
    return make_error(ErrorCode::kMalformed, index.string() + ": " + e.what());
  }
  retrain();
  return {};
}

}  // namespace nadine::vision
