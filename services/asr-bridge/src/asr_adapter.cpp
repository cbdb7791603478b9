#include "asr_adapter.h"

#include <cmath>
#include <limits>

#include "nadine/common/lifecycle.h"
#include "nadine/common/log.h"
#include "nadine/common/user_id.h"
#include "nadine/dds/topics.h"

namespace nadine::asr {
namespace {

// 60 s of 20 ms chunks: a pipeline stalled by a slow HTTP backend catches up; beyond that the
// oldest inputs go (counted) rather than memory.
constexpr std::size_t kInboxLimit = 3000;

float direction_or_nan(const std::optional<double>& d) {
  return d ? static_cast<float>(*d) : std::numeric_limits<float>::quiet_NaN();
}

}  // namespace

AsrAdapter::AsrAdapter(std::unique_ptr<AsrPipeline> pipeline, const Clock& clock)
    : pipeline_(std::move(pipeline)), clock_(clock) {}

AsrAdapter::~AsrAdapter() {
  // Subscribers first: their listener threads call enqueue().
  audio_.reset();
  audio_out_.reset();
  robot_speech_.reset();
  faces_.reset();
  users_.reset();
}

Result<std::unique_ptr<AsrAdapter>> AsrAdapter::create(std::shared_ptr<dds::Participant> participant,
                                                       std::unique_ptr<AsrPipeline> pipeline, const Clock& clock) {
  std::unique_ptr<AsrAdapter> self(new AsrAdapter(std::move(pipeline), clock));
  auto activity = dds::Publisher<nadine::VoiceActivity>::create(participant, dds::topics::kVoiceActivity);
  if (!activity) return activity.error();
  self->activity_ = std::move(activity).value();
  auto utterances = dds::Publisher<nadine::Utterance>::create(participant, dds::topics::kUtterance);
  if (!utterances) return utterances.error();
  self->utterances_ = std::move(utterances).value();

  AsrAdapter* me = self.get();
  auto audio = dds::Subscriber<nadine::AudioChunk>::create(
      participant, dds::topics::kAudioChunk, [me](const nadine::AudioChunk& m) { me->enqueue(from_message(m)); });
  if (!audio) return audio.error();
  self->audio_ = std::move(audio).value();
  // The robot's own voice is needed only to cancel its echo; without a canceller it is not heard.
  if (me->pipeline_->echo_canceller() != nullptr) {
    auto audio_out = dds::Subscriber<nadine::AudioChunk>::create(
        participant, dds::topics::kAudioOut, [me](const nadine::AudioChunk& m) { me->enqueue(FarEnd{from_message(m)}); });
    if (!audio_out) return audio_out.error();
    self->audio_out_ = std::move(audio_out).value();
  }
  auto speech = dds::Subscriber<nadine::RobotSpeech>::create(
      participant, dds::topics::kRobotSpeech, [me](const nadine::RobotSpeech& m) {
        if (auto state = parse_robot_speech_state(m.state().to_string())) me->enqueue(*state);
      });
  if (!speech) return speech.error();
  self->robot_speech_ = std::move(speech).value();
  auto faces = dds::Subscriber<nadine::FaceArray>::create(participant, dds::topics::kFaces, [me](const nadine::FaceArray& m) {
    Faces f{m.camera_id(), {}};
    for (const auto& face : m.faces())
      f.faces.push_back(FaceBearing{face.user_id().to_string(), static_cast<double>(face.bearing_deg()), false});
    me->enqueue(std::move(f));
  });
  if (!faces) return faces.error();
  self->faces_ = std::move(faces).value();
  auto users = dds::Subscriber<nadine::UserState>::create(participant, dds::topics::kUserState, [me](const nadine::UserState& m) {
    me->enqueue(UserStateInput{m.user_id().to_string(), m.present(), m.is_active_user()});
  });
  if (!users) return users.error();
  self->users_ = std::move(users).value();
  return self;
}

std::optional<RobotSpeechState> AsrAdapter::parse_robot_speech_state(const std::string& state) {
  if (state == "started") return RobotSpeechState::kStarted;
  if (state == "viseme") return RobotSpeechState::kViseme;
  if (state == "finished") return RobotSpeechState::kFinished;
  if (state == "interrupted") return RobotSpeechState::kInterrupted;
  return std::nullopt;
}

audio::AudioChunk AsrAdapter::from_message(const nadine::AudioChunk& m) {
  audio::AudioChunk c;
  c.mic_id = m.mic_id();
  c.seq = m.seq();
  c.stamp = m.stamp();
  c.sample_rate = m.sample_rate();
  c.channels = m.channels();
  c.samples = m.samples();
  return c;
}

nadine::Utterance AsrAdapter::to_message(const UtteranceEvent& u, Nanos stamp) {
  nadine::Utterance m;
  m.utterance_id(u.utterance_id);
  // Ids come from perception/user_state (string<64>, as here); one that does not fit is unknown
  // rather than cut, since a cut id could name another person.
  m.user_id(fits_user_id(u.user_id) ? u.user_id : std::string());
  m.text(u.text);
  m.confidence(static_cast<float>(u.confidence));
  m.start(u.start);
  m.end(u.end);
  m.direction_deg(direction_or_nan(u.direction_deg));
  m.is_final(u.is_final);
  m.stamp(stamp);
  m.turn_state(u.turn_state);
  return m;
}

nadine::VoiceActivity AsrAdapter::to_message(const VoiceActivityEvent& v) {
  nadine::VoiceActivity m;
  m.mic_id(v.mic_id);
  m.speaking(v.speaking);
  m.stamp(v.stamp);
  m.direction_deg(direction_or_nan(v.direction_deg));
  return m;
}

void AsrAdapter::enqueue(Input input) {
  {
    std::lock_guard lock(inbox_mutex_);
    inbox_.push_back(std::move(input));
    ++inputs_received_;
    if (inbox_.size() > kInboxLimit) {
      inbox_.pop_front();
      if (dropped_++ == 0) log::warn("asr: falling behind; dropping the oldest inputs");
    }
  }
  inbox_ready_.notify_one();
}

void AsrAdapter::type_text(std::string text, std::string user_id) { enqueue(Typed{std::move(text), std::move(user_id)}); }

std::uint64_t AsrAdapter::dropped_inputs() const {
  std::lock_guard lock(inbox_mutex_);
  return dropped_;
}

std::uint64_t AsrAdapter::inputs_received() const {
  std::lock_guard lock(inbox_mutex_);
  return inputs_received_;
}

void AsrAdapter::publish(std::vector<AsrEvent>&& events) {
  for (auto& e : events) {
    if (auto* va = std::get_if<VoiceActivityEvent>(&e)) {
      if (activity_->write(to_message(*va))) ++published_activity_;
    } else if (auto* u = std::get_if<UtteranceEvent>(&e)) {
      const Nanos now = clock_.now();
      if (u->is_final) {
        log::info("utterance {} user '{}' ({}): \"{}\" conf {:.2f}{}{}", u->utterance_id, u->user_id, u->attribution,
                  u->text, u->confidence, u->direction_deg ? fmt::format(" dir {:.0f} deg", *u->direction_deg) : "",
                  u->end_reason.empty() ? "" : fmt::format(" (end of turn after {} ms: {})", u->end_silence_ms, u->end_reason));
      } else if (!u->turn_state.empty()) {
        log::debug("utterance {} {}: \"{}\"", u->utterance_id, u->turn_state, u->text);
      } else {
        // Partials also ride on voice_activity, for displays that follow only that topic.
        nadine::VoiceActivity va;
        va.mic_id(u->mic_id);
        va.speaking(true);
        va.stamp(u->end);
        va.direction_deg(direction_or_nan(u->direction_deg));
        va.partial_text(u->text);
        if (activity_->write(va)) ++published_activity_;
      }
      if (utterances_->write(to_message(*u, now)) && u->is_final) ++published_utterances_;
    }
  }
}

std::size_t AsrAdapter::process() {
  std::deque<Input> batch;
  {
    std::lock_guard lock(inbox_mutex_);
    batch.swap(inbox_);
  }
  for (Input& input : batch) {
    if (auto* chunk = std::get_if<audio::AudioChunk>(&input)) {
      publish(pipeline_->on_audio(*chunk));
    } else if (auto* far = std::get_if<FarEnd>(&input)) {
      pipeline_->on_far_end(far->chunk);
    } else if (auto* state = std::get_if<RobotSpeechState>(&input)) {
      publish(pipeline_->on_robot_speech(*state));
    } else if (auto* faces = std::get_if<Faces>(&input)) {
      const Nanos now = pipeline_->audio_time();
      faces_by_camera_[faces->camera_id] = {now, std::move(faces->faces)};
      std::vector<FaceBearing> all;
      const Nanos timeout = millis(pipeline_->config().attribution.faces_timeout_ms);
      for (auto it = faces_by_camera_.begin(); it != faces_by_camera_.end();) {
        if (now - it->second.first > timeout) {
          it = faces_by_camera_.erase(it);
          continue;
        }
        all.insert(all.end(), it->second.second.begin(), it->second.second.end());
        ++it;
      }
      pipeline_->on_faces(std::move(all));
    } else if (auto* user = std::get_if<UserStateInput>(&input)) {
      pipeline_->on_user_state(user->user_id, user->present, user->active);
    } else if (auto* typed = std::get_if<Typed>(&input)) {
      publish(pipeline_->on_typed_text(typed->text, typed->user_id));
    }
  }
  return batch.size();
}

void AsrAdapter::wait_for_work(std::chrono::milliseconds max_wait) {
  std::unique_lock lock(inbox_mutex_);
  inbox_ready_.wait_for(lock, max_wait, [this] { return !inbox_.empty(); });
}

void AsrAdapter::run_until_stopped() {
  while (!stop_requested()) {
    wait_for_work(std::chrono::milliseconds(100));
    process();
  }
  process();
}

}  // namespace nadine::asr
