#include "animation_adapter.h"

#include <nadine/common/log.h>

#include "nadine/dds/topics.h"

namespace nadine::animation {

AnimationAdapter::AnimationAdapter(AnimationEngine& engine) : engine_(engine) {}

AnimationAdapter::~AnimationAdapter() {
  // Inputs first, so nothing reaches the engine or the queue while we stop.
  responses_.reset();
  affect_.reset();
  users_.reset();
  status_.reset();
  utterances_.reset();
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    stopping_ = true;
  }
  queue_ready_.notify_all();
  if (worker_.joinable()) worker_.join();
}

ResponseSegment AnimationAdapter::to_segment(const nadine::RobotResponse& r) {
  ResponseSegment s;
  s.response_id = r.response_id();
  s.segment_index = r.segment_index();
  s.is_last_segment = r.is_last_segment();
  s.text = r.text();
  s.category = r.category().to_string();
  s.gesture = r.gesture().to_string();
  s.appraisal_emotion = r.appraisal().emotion().to_string();
  s.appraisal_intensity = r.appraisal().intensity();
  return s;
}

AffectInput AnimationAdapter::to_affect(const nadine::AffectState& s) {
  AffectInput a;
  a.emotion = s.emotion().label().to_string();
  if (a.emotion.empty()) a.emotion = "neutral";
  a.intensity = static_cast<float>(s.emotion().intensity());
  a.mood.pleasure = static_cast<float>(s.mood().pad().p());
  a.mood.arousal = static_cast<float>(s.mood().pad().a());
  a.mood.dominance = static_cast<float>(s.mood().pad().d());
  return a;
}

UserUpdate AnimationAdapter::to_user(const nadine::UserState& s) {
  UserUpdate u;
  u.user_id = s.user_id().to_string();
  u.present = s.present();
  u.is_active_user = s.is_active_user();
  u.bearing_deg = s.location().bearing_deg();
  u.elevation_deg = s.location().elevation_deg();
  return u;
}

std::optional<AgentState> AnimationAdapter::to_agent_state(const std::string& state) {
  if (state == "idle") return AgentState::kIdle;
  if (state == "listening") return AgentState::kListening;
  if (state == "thinking") return AgentState::kThinking;
  if (state == "speaking") return AgentState::kSpeaking;
  return std::nullopt;
}

Result<std::unique_ptr<AnimationAdapter>> AnimationAdapter::create(std::shared_ptr<dds::Participant> participant,
                                                                   AnimationEngine& engine) {
  std::unique_ptr<AnimationAdapter> self(new AnimationAdapter(engine));
  auto frames = dds::Publisher<nadine::AnimationFrame>::create(participant, dds::topics::kAnimationFrame);
  if (!frames) return frames.error();
  self->frames_ = std::move(frames).value();
  auto speech = dds::Publisher<nadine::RobotSpeech>::create(participant, dds::topics::kRobotSpeech);
  if (!speech) return speech.error();
  self->speech_ = std::move(speech).value();
  auto audio = dds::Publisher<nadine::AudioChunk>::create(participant, dds::topics::kAudioOut);
  if (!audio) return audio.error();
  self->audio_ = std::move(audio).value();

  std::vector<nadine::Channel> channels;
  for (const auto& c : engine.rig().channels) {
    nadine::Channel ch;
    ch.name(c.name);
    ch.value(c.neutral);
    channels.push_back(ch);
  }
  self->frame_msg_.channels(channels);

  self->worker_ = std::thread([raw = self.get()] { raw->synthesis_loop(); });

  AnimationAdapter* raw = self.get();
  auto responses = dds::Subscriber<nadine::RobotResponse>::create(
      participant, dds::topics::kRobotResponse, [raw](const nadine::RobotResponse& r) {
        {
          std::lock_guard<std::mutex> lock(raw->queue_mutex_);
          raw->queue_.push_back(to_segment(r));
        }
        raw->queue_ready_.notify_one();
      });
  if (!responses) return responses.error();
  self->responses_ = std::move(responses).value();
  auto affect = dds::Subscriber<nadine::AffectState>::create(
      participant, dds::topics::kAffectState, [raw](const nadine::AffectState& s) { raw->engine_.on_affect(to_affect(s)); });
  if (!affect) return affect.error();
  self->affect_ = std::move(affect).value();
  auto users = dds::Subscriber<nadine::UserState>::create(
      participant, dds::topics::kUserState, [raw](const nadine::UserState& s) { raw->engine_.on_user(to_user(s)); });
  if (!users) return users.error();
  self->users_ = std::move(users).value();
  auto status = dds::Subscriber<nadine::AgentStatus>::create(
      participant, dds::topics::kAgentStatus, [raw](const nadine::AgentStatus& s) {
        const std::string text = s.state().to_string();
        if (auto state = to_agent_state(text)) {
          raw->engine_.on_agent_status(*state);
        } else {
          log::warn("animation: ignoring agent status '{}'", text);
        }
      });
  if (!status) return status.error();
  self->status_ = std::move(status).value();
  // The user's confirmed turn: a statement earns a nod while a late answer is found, a question not.
  auto utterances = dds::Subscriber<nadine::Utterance>::create(
      participant, dds::topics::kUtterance, [raw](const nadine::Utterance& u) {
        if (u.is_final()) raw->engine_.on_user_utterance(u.text());
      });
  if (!utterances) return utterances.error();
  self->utterances_ = std::move(utterances).value();
  return self;
}

void AnimationAdapter::synthesis_loop() {
  while (true) {
    ResponseSegment segment;
    {
      std::unique_lock<std::mutex> lock(queue_mutex_);
      queue_ready_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      segment = std::move(queue_.front());
      queue_.pop_front();
    }
    if (auto status = engine_.on_response_segment(segment); !status) {
      log::warn("animation: response {} segment {} not spoken: {}", segment.response_id, segment.segment_index,
                status.error().describe());
    }
  }
}

void AnimationAdapter::publish(const TickResult& result) {
  frame_msg_.seq(result.frame.seq);
  frame_msg_.stamp(result.frame.stamp);
  auto& channels = frame_msg_.channels();
  for (std::size_t i = 0; i < channels.size() && i < result.frame.values.size(); ++i) channels[i].value(result.frame.values[i]);
  frames_->write(frame_msg_);

  for (const auto& chunk : result.audio) {
    nadine::AudioChunk msg;
    msg.mic_id(0);
    msg.seq(chunk.seq);
    msg.stamp(chunk.stamp);
    msg.sample_rate(static_cast<uint32_t>(chunk.sample_rate));
    msg.channels(1);
    msg.samples(chunk.samples);
    msg.response_id(chunk.response_id);
    audio_->write(msg);
  }
  for (const auto& ev : result.events) {
    nadine::RobotSpeech msg;
    msg.response_id(ev.response_id);
    msg.state(speech_state_name(ev.state));
    msg.text(ev.text);
    msg.viseme(ev.viseme);
    msg.stamp(ev.stamp);
    msg.audio_offset_ns(ev.audio_offset_ns);
    speech_->write(msg);
  }
  // The body while the agent thinks rides on the same topic, with no response id (README).
  for (const auto& b : result.body) {
    nadine::RobotSpeech msg;
    msg.response_id("");
    msg.state(b.kind);
    msg.text(b.detail);
    msg.stamp(b.stamp);
    msg.audio_offset_ns(static_cast<std::int64_t>(b.elapsed_ms * 1e6));
    speech_->write(msg);
  }
}

}  // namespace nadine::animation
