#include "nadine/vision/vision_adapter.h"

#include <cmath>
#include <deque>
#include <mutex>
#include <optional>
#include <string>

#include "nadine/common/log.h"
#include "nadine/dds/endpoint.h"
#include "nadine/dds/topics.h"
#include "nadine/vision/face_gallery.h"
#include "nadine/vision/vision_pipeline.h"

namespace nadine::vision {

namespace {

constexpr float kRadToDeg = 57.29577951308232f;

nadine::Expression to_dds(const vision::Expression& e) {
  nadine::Expression out;
  out.label(e.valid ? to_string(e.label) : "neutral");
  out.confidence(e.valid ? e.confidence : 0.0f);
  if (e.valid) {
    for (std::size_t i = 0; i < all_emotions().size(); ++i) {
      nadine::ExpressionScore s;
      s.label(to_string(all_emotions()[i]));
      s.score(e.scores[i]);
      out.scores().push_back(s);
    }
  }
  return out;
}

nadine::UserState to_dds(const UserStateEvent& e, Nanos now) {
  nadine::UserState s;
  s.user_id(e.user_id);
  s.present(e.present);
  s.is_new(e.is_new);
  s.name(e.name);
  s.emotion(e.emotion.valid ? to_string(e.emotion.label) : "neutral");
  s.emotion_confidence(e.emotion.valid ? e.emotion.confidence : 0.0f);
  s.location().bearing_deg(e.location.bearing_rad * kRadToDeg);
  s.location().elevation_deg(e.location.elevation_rad * kRadToDeg);
  s.location().distance_m(e.location.distance_m);
  s.last_seen(e.last_seen);
  s.is_active_user(e.is_active_user);
  s.stamp(now);
  return s;
}

}  // namespace

struct VisionAdapter::Impl {
  VisionConfig config;
  const Clock* clock = nullptr;
  std::unique_ptr<VisionPipeline> pipeline;
  std::unique_ptr<dds::Publisher<nadine::FaceArray>> faces_pub;
  std::unique_ptr<dds::Publisher<nadine::UserState>> users_pub;
  std::unique_ptr<dds::Subscriber<nadine::VideoFrame>> frames_sub;
  std::unique_ptr<dds::Subscriber<nadine::MemoryEvent>> memory_sub;
  std::unique_ptr<dds::Subscriber<nadine::VoiceActivity>> voice_sub;

  std::mutex mutex;  // guards what the DDS listener threads hand over
  std::optional<nadine::VideoFrame> newest;
  std::deque<std::string> forgets;
  std::optional<float> voice_bearing_rad;
  std::uint64_t received = 0, processed = 0, dropped = 0, malformed = 0;
  std::uint32_t faces_seq = 0;

  void publish_states(const std::vector<UserStateEvent>& events, Nanos now) {
    for (const auto& e : events) users_pub->write(to_dds(e, now));
  }
};

VisionAdapter::VisionAdapter() : impl_(std::make_unique<Impl>()) {}
VisionAdapter::~VisionAdapter() {
  // Subscribers first: their callbacks touch the rest.
  impl_->frames_sub.reset();
  impl_->memory_sub.reset();
  impl_->voice_sub.reset();
}

Result<std::unique_ptr<VisionAdapter>> VisionAdapter::create(std::shared_ptr<dds::Participant> participant,
                                                             const VisionConfig& config, const Clock& clock) {
  std::unique_ptr<VisionAdapter> self(new VisionAdapter());
  Impl& d = *self->impl_;
  d.config = config;
  d.clock = &clock;
  auto pipeline = VisionPipeline::create(config);
  if (!pipeline) return pipeline.error();
  d.pipeline = std::move(pipeline.value());

  auto faces = dds::Publisher<nadine::FaceArray>::create(participant, dds::topics::kFaces);
  if (!faces) return faces.error();
  d.faces_pub = std::move(faces.value());
  auto users = dds::Publisher<nadine::UserState>::create(participant, dds::topics::kUserState);
  if (!users) return users.error();
  d.users_pub = std::move(users.value());

  Impl* impl = self->impl_.get();
  auto frames = dds::Subscriber<nadine::VideoFrame>::create(participant, dds::topics::kVideoFrame,
                                                            [impl](const nadine::VideoFrame& f) {
    if (impl->config.camera_id >= 0 && f.camera_id() != impl->config.camera_id) return;
    std::lock_guard lock(impl->mutex);
    if (impl->newest) ++impl->dropped;
    impl->newest = f;
    ++impl->received;
  });
  if (!frames) return frames.error();
  d.frames_sub = std::move(frames.value());
  auto memory = dds::Subscriber<nadine::MemoryEvent>::create(participant, dds::topics::kMemoryEvent,
                                                             [impl](const nadine::MemoryEvent& e) {
    if (std::string(e.kind()) != "forget") return;
    std::lock_guard lock(impl->mutex);
    impl->forgets.push_back(std::string(e.user_id()));
  });
  if (!memory) return memory.error();
  d.memory_sub = std::move(memory.value());
  auto voice = dds::Subscriber<nadine::VoiceActivity>::create(participant, dds::topics::kVoiceActivity,
                                                              [impl](const nadine::VoiceActivity& v) {
    if (!v.speaking() || !std::isfinite(v.direction_deg())) return;
    std::lock_guard lock(impl->mutex);
    impl->voice_bearing_rad = v.direction_deg() / kRadToDeg;
  });
  if (!voice) return voice.error();
  d.voice_sub = std::move(voice.value());
  log::info("vision: detector {}, recognizer {}, {} known users, expression {}", config.detection.detector,
            d.pipeline->gallery().recognizer_name(), d.pipeline->gallery().users().size(),
            config.expression.enabled ? (config.expression.ferplus_model.empty() ? "landmark rules" : "FER+") : "off");
  return self;
}

bool VisionAdapter::tick() {
  Impl& d = *impl_;
  std::optional<nadine::VideoFrame> frame;
  std::deque<std::string> forgets;
  std::optional<float> voice;
  {
    std::lock_guard lock(d.mutex);
    frame.swap(d.newest);
    forgets.swap(d.forgets);
    voice.swap(d.voice_bearing_rad);
  }
  const Nanos now = d.clock->now();
  if (voice) d.pipeline->set_voice_direction(*voice, now);
  for (const auto& user_id : forgets) {
    auto events = d.pipeline->forget(user_id, now);
    if (!events) {
      log::warn("vision: forget {}: {}", user_id, events.error().describe());
      continue;
    }
    log::info("vision: forgot {}", user_id);
    d.publish_states(*events, now);
  }
  if (!frame) return false;

  auto image = decode_video_frame(std::string(frame->encoding()), static_cast<int>(frame->width()),
                                  static_cast<int>(frame->height()), frame->data().data(), frame->data().size());
  if (!image) {
    std::lock_guard lock(d.mutex);
    if (d.malformed++ % 100 == 0) log::warn("vision: bad frame from camera {}: {}", frame->camera_id(), image.error().describe());
    return false;
  }
  const VisionOutput out = d.pipeline->process(*image, now);

  nadine::FaceArray faces;
  faces.camera_id(frame->camera_id());
  faces.seq(d.faces_seq++);
  faces.stamp(frame->stamp());  // the grab time: consumers line faces up with the image
  for (const auto& f : out.faces) {
    nadine::Face face;
    face.track_id(f.track_id);
    face.user_id(f.user_id);
    face.name(f.name);
    face.identity_confidence(f.identity_confidence);
    face.bbox().x(f.bbox.x);
    face.bbox().y(f.bbox.y);
    face.bbox().width(f.bbox.width);
    face.bbox().height(f.bbox.height);
    face.bearing_deg(f.location.bearing_rad * kRadToDeg);
    face.elevation_deg(f.location.elevation_rad * kRadToDeg);
    face.distance_m(f.location.distance_m);
    face.expression(to_dds(f.expression));
    faces.faces().push_back(face);
  }
  d.faces_pub->write(faces);
  d.publish_states(out.user_events, now);
  std::lock_guard lock(d.mutex);
  ++d.processed;
  return true;
}

std::uint64_t VisionAdapter::frames_processed() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->processed;
}
std::uint64_t VisionAdapter::frames_dropped() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->dropped;
}
std::uint64_t VisionAdapter::frames_malformed() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->malformed;
}

}  // namespace nadine::vision
