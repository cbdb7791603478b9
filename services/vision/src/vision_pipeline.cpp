#include "nadine/vision/vision_pipeline.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <time.h>

#include <cmath>

#include "nadine/common/log.h"
#include "nadine/vision/camera_model.h"
#include "nadine/vision/expression.h"
#include "nadine/vision/face_detector.h"
#include "nadine/vision/face_gallery.h"
#include "nadine/vision/face_tracker.h"
#include "nadine/vision/identity_resolver.h"
#include "nadine/vision/landmarks.h"
#include "nadine/vision/person_detector.h"
#include "nadine/vision/user_state_tracker.h"

namespace nadine::vision {

namespace {

// CPU time of this thread, for the stage figures only (no decision depends on it): what a stage
// costs on one core, whatever else the machine runs.
class StageTimer {
 public:
  StageTimer() : start_(thread_cpu_ms()) {}
  double elapsed_ms() const { return thread_cpu_ms() - start_; }

 private:
  static double thread_cpu_ms() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) / 1e6;
  }
  double start_;
};

Nanos period_of(double hz) { return hz > 0 ? static_cast<Nanos>(1e9 / hz) : 0; }

constexpr double kMaxEyeLineDeg = 15.0;
constexpr double kMaxYawProxy = 0.25;  // nose tip a quarter IOD off the eye midpoint: clearly turned
constexpr double kMinOpenEar = 0.15;   // below: a blink (open eyes in dlib's examples: p10 0.18)

}  // namespace

Result<cv::Mat> decode_video_frame(const std::string& encoding, int width, int height, const std::uint8_t* data,
                                   std::size_t size) {
  if (width <= 0 || height <= 0) return make_error(ErrorCode::kMalformed, "frame size is not positive");
  if (data == nullptr || size == 0) return make_error(ErrorCode::kMalformed, "empty frame payload");
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (encoding == "jpeg") {
    cv::Mat image = cv::imdecode(cv::Mat(1, static_cast<int>(size), CV_8UC1, const_cast<std::uint8_t*>(data)),
                                 cv::IMREAD_COLOR);
    if (image.empty()) return make_error(ErrorCode::kMalformed, "JPEG payload does not decode");
    if (image.cols != width || image.rows != height) {
      return make_error(ErrorCode::kMalformed, "JPEG size differs from the header");
    }
    return image;
  }
  if (encoding == "bgr8" || encoding == "gray8") {
    const int channels = encoding == "bgr8" ? 3 : 1;
    if (size != pixels * static_cast<std::size_t>(channels)) {
      return make_error(ErrorCode::kMalformed, encoding + " payload has " + std::to_string(size) + " bytes, expected " +
                                                   std::to_string(pixels * static_cast<std::size_t>(channels)));
    }
    cv::Mat view(height, width, channels == 3 ? CV_8UC3 : CV_8UC1, const_cast<std::uint8_t*>(data));
    cv::Mat out;
    if (channels == 1) cv::cvtColor(view, out, cv::COLOR_GRAY2BGR);
    else out = view.clone();
    return out;
  }
  return make_error(ErrorCode::kMalformed, "unknown encoding '" + encoding + "'");
}

struct VisionPipeline::TrackState {
  Nanos last_identity = -1;
  Nanos last_expression = -1;
  Nanos last_features = -1;
  ExpressionFeatures features;
  TrackIdentity identity;
  bool announce_new = false;
  std::unique_ptr<ExpressionSmoother> smoother;
};

VisionPipeline::VisionPipeline(VisionConfig config) : config_(std::move(config)) {}
VisionPipeline::~VisionPipeline() = default;

Result<std::unique_ptr<VisionPipeline>> VisionPipeline::create(const VisionConfig& config) {
  std::unique_ptr<VisionPipeline> p(new VisionPipeline(config));
  auto detector = make_face_detector(config.detection);
  if (!detector) return detector.error();
  p->detector_ = std::move(detector.value());
  p->verifier_ = make_face_verifier(config.detection);
  p->tracker_ = std::make_unique<FaceTracker>(config.tracking, p->verifier_ != nullptr);
  auto gallery = FaceGallery::create(config.identity);
  if (!gallery) return gallery.error();
  p->gallery_ = std::move(gallery.value());
  p->identity_ = std::make_unique<IdentityResolver>(config.identity, *p->gallery_);
  if (config.expression.enabled) {
    auto predictor = LandmarkPredictor::create(config.expression.landmark_model);
    if (!predictor) return predictor.error();
    p->landmarks_ = std::move(predictor.value());
    if (!config.expression.ferplus_model.empty()) {
      auto fer = FerPlusClassifier::create(config.expression.ferplus_model);
      if (!fer) return fer.error();
      p->ferplus_ = std::move(fer.value());
    }
  }
  if (config.people.enabled) p->people_ = std::make_unique<PersonDetector>(config.people.detect_width);
  p->users_ = std::make_unique<UserStateTracker>(config.users);
  return p;
}

std::string VisionPipeline::active_user() const { return users_->active_user(); }
std::uint64_t VisionPipeline::tracks_started() const { return tracker_->started(); }
std::uint64_t VisionPipeline::tracks_confirmed() const { return tracker_->confirmed_count(); }

void VisionPipeline::set_voice_direction(float bearing_rad, Nanos now) { users_->set_voice_direction(bearing_rad, now); }

Status VisionPipeline::set_name(const std::string& user_id, const std::string& name) {
  return gallery_->set_name(user_id, name);
}

Result<std::vector<UserStateEvent>> VisionPipeline::forget(const std::string& user_id, Nanos now) {
  if (auto forgotten = identity_->forget(user_id); !forgotten) return forgotten.error();
  baselines_.erase(user_id);
  for (auto& [id, state] : track_states_) {
    if (state->identity.user_id == user_id) state->identity = TrackIdentity{};
  }
  std::vector<UserStateEvent> events;
  if (auto last = users_->forget(user_id, now)) events.push_back(*last);
  return events;
}

VisionOutput VisionPipeline::process(const cv::Mat& frame, Nanos now) {
  VisionOutput out;
  StageTimer total;
  if (frame.empty()) return out;
  cv::Mat bgr = frame;
  if (bgr.channels() == 1) cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
  const CameraModel camera(config_.camera, bgr.cols, bgr.rows);

  StageTimer detect_timer;
  // A full-frame search at full_frame_hz (and whenever nothing is tracked); in between, only the
  // regions where the tracks are predicted to be: a fraction of the cost.
  std::vector<BoxPx> predicted;
  for (const Track& t : tracker_->tracks()) {
    const float dt = static_cast<float>(to_seconds(now - t.last_seen));
    BoxPx p = t.box;
    p.x += t.vx * dt;
    p.y += t.vy * dt;
    predicted.push_back(p);
  }
  const bool full_search = predicted.empty() || last_full_detection_ < 0 ||
                           now - last_full_detection_ >= period_of(config_.detection.full_frame_hz);
  std::vector<FaceDetection> detections;
  if (full_search) {
    detections = detector_->detect(bgr);
    last_full_detection_ = now;
  } else {
    detections = detector_->detect_near(bgr, predicted);
  }
  out.times.full_detection = full_search;
  out.times.detect_ms = detect_timer.elapsed_ms();

  StageTimer track_timer;
  std::vector<BoxPx> boxes;
  for (const auto& d : detections) boxes.push_back(d.box);
  out.detections = boxes;
  tracker_->update(boxes, now);
  for (std::uint32_t id : tracker_->dropped()) {
    identity_->drop_track(id);
    track_states_.erase(id);
    baselines_.erase("t" + std::to_string(id));
  }
  out.times.track_ms = track_timer.elapsed_ms();
  if (verifier_) {
    // New faces need the second cue before they are confirmed; a track is verified once.
    StageTimer verify_timer;
    std::vector<std::uint32_t> verified;
    for (const Track& track : tracker_->tracks()) {
      if (track.verified || !track.matched_now()) continue;
      ++out.times.verify_runs;
      if (verifier_->confirms(bgr, track.last_detection)) verified.push_back(track.id);
    }
    for (std::uint32_t id : verified) tracker_->mark_verified(id);
    out.times.verify_ms = verify_timer.elapsed_ms();
  }
  const std::vector<Track>& tracks = tracker_->tracks();

  cv::Mat gray;  // landmarks want grey; made once per frame when needed
  std::vector<UserSighting> sightings;
  const Nanos identity_period = period_of(config_.identity.identify_hz);
  const Nanos expression_period = period_of(config_.expression.expression_hz);

  for (const Track& track : tracks) {
    if (!track.confirmed() || !track.matched_now()) continue;
    auto& state_ptr = track_states_[track.id];
    if (!state_ptr) {
      state_ptr = std::make_unique<TrackState>();
      state_ptr->smoother = std::make_unique<ExpressionSmoother>(
          static_cast<Nanos>(config_.expression.smoothing_s * 1e9), config_.expression.change_frames);
    }
    TrackState& state = *state_ptr;
    const FaceDetection& detection = detections[static_cast<std::size_t>(track.detection_index)];

    // Expression (and the pose cues the identity gates use) at the expression rate.
    if (landmarks_ && (state.last_expression < 0 || now - state.last_expression >= expression_period)) {
      StageTimer t;
      if (gray.empty()) cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
      const Landmarks points = landmarks_->predict(gray, detection.box);
      state.features = compute_features(points);
      state.last_features = now;
      const std::string key = state.identity.user_id.empty() ? "t" + std::to_string(track.id) : state.identity.user_id;
      auto& baseline = baselines_[key];
      if (!baseline) baseline = std::make_unique<BaselineEstimator>(static_cast<Nanos>(config_.expression.baseline_s * 1e9));
      baseline->add(state.features, now);
      const auto scores = ferplus_ ? ferplus_->classify(bgr, detection.box)
                                   : score_expression(state.features, baseline->baseline());
      state.smoother->update(scores, now);
      state.last_expression = now;
      out.times.expression_ms += t.elapsed_ms();
      ++out.times.expression_runs;
    }

    // Identity at the identity rate.
    if (state.last_identity < 0 || now - state.last_identity >= identity_period) {
      StageTimer t;
      state.last_identity = now;
      auto prepared = gallery_->prepare(bgr, detection);
      if (prepared) {
        CropQuality quality;
        quality.face_width_px = detection.box.width;
        quality.sharpness = sharpness_of(*prepared);
        // Pose gate only with fresh landmarks (within two expression periods).
        if (state.last_features >= 0 && now - state.last_features <= 2 * std::max<Nanos>(expression_period, millis(100))) {
          quality.frontal = std::abs(state.features.eye_line_deg) <= kMaxEyeLineDeg &&
                            std::abs(state.features.yaw_proxy) <= kMaxYawProxy;
          quality.eyes_open = state.features.ear >= kMinOpenEar;
        }
        const std::string before = state.identity.user_id;
        state.identity = identity_->observe(track.id, *prepared, quality, now);
        if (state.identity.newly_enrolled) state.announce_new = true;
        if (before.empty() && !state.identity.user_id.empty()) {
          // The track's provisional expression baseline becomes the user's if they had none.
          auto provisional = baselines_.find("t" + std::to_string(track.id));
          if (provisional != baselines_.end()) {
            if (!baselines_.count(state.identity.user_id)) baselines_[state.identity.user_id] = std::move(provisional->second);
            baselines_.erase("t" + std::to_string(track.id));
          }
        }
      }
      out.times.identity_ms += t.elapsed_ms();
      ++out.times.identity_runs;
    } else {
      state.identity = identity_->current(track.id);
    }

    FaceObservation face;
    face.track_id = track.id;
    face.user_id = state.identity.user_id;
    face.name = face.user_id.empty() ? std::string() : gallery_->name_of(face.user_id);
    face.identity_confidence = face.user_id.empty() ? 0.0f : state.identity.confidence;
    face.identity_uncertain = state.identity.uncertain;
    face.bbox = track.box;
    face.location = camera.locate_face(track.box);
    face.expression = state.smoother->current();
    out.faces.push_back(face);

    if (!face.user_id.empty()) {
      UserSighting s;
      s.user_id = face.user_id;
      s.name = face.name;
      s.newly_enrolled = state.announce_new;
      state.announce_new = false;
      s.location = face.location;
      s.expression = face.expression;
      s.frontalness = state.last_features >= 0 ? std::max(0.0, 1.0 - std::abs(state.features.yaw_proxy) / 0.3) : 0.5;
      sightings.push_back(std::move(s));
    }
  }

  if (people_ && (last_people_run_ < 0 || now - last_people_run_ >= period_of(config_.people.person_hz))) {
    StageTimer t;
    last_people_run_ = now;
    last_people_.clear();
    for (const auto& [box, score] : people_->detect(bgr)) {
      PersonObservation p;
      p.bbox = box;
      p.score = score;
      p.location = camera.locate_point(box.cx(), box.y + box.height * 0.15f);  // about head height
      last_people_.push_back(p);
    }
    out.people_updated = true;
    out.times.people_ms = t.elapsed_ms();
    out.times.people_ran = true;
  }
  out.people = last_people_;
  out.user_events = users_->update(sightings, now);
  out.times.total_ms = total.elapsed_ms();
  return out;
}

}  // namespace nadine::vision
