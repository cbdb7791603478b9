#pragma once
// AsrAdapter: binds AsrPipeline to DDS. Listener threads only queue what arrives (audio chunks,
// the robot's played audio from speech/audio_out, robot-speech states, faces, user states, typed
// text) in arrival order; one processing thread
// (run_until_stopped, or a test calling process()) owns the pipeline, feeds the inputs in that
// order (so the self-voice gate sees robot speech, and the echo canceller the robot's audio, where
// it fell in the microphone's audio) and publishes
// perception/voice_activity and perception/utterance.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <variant>

#include "nadine/asr/asr_pipeline.h"
#include "nadine/common/clock.h"
#include "nadine/common/result.h"
#include "nadine/dds/endpoint.h"

namespace nadine::asr {

class AsrAdapter {
 public:
  // `pipeline` is built by the caller (AsrPipeline::create) so model errors surface before DDS.
  static Result<std::unique_ptr<AsrAdapter>> create(std::shared_ptr<dds::Participant> participant,
                                                    std::unique_ptr<AsrPipeline> pipeline, const Clock& clock);
  ~AsrAdapter();

  // Typed input (stdin of the "text" backend, a console): queued like everything else.
  void type_text(std::string text, std::string user_id = "");

  // Feeds every queued input through the pipeline and publishes the events; returns how many
  // inputs it handled.
  std::size_t process();
  void wait_for_work(std::chrono::milliseconds max_wait);
  void run_until_stopped();

  std::uint64_t published_utterances() const { return published_utterances_; }
  std::uint64_t published_activity() const { return published_activity_; }
  std::uint64_t dropped_inputs() const;
  std::uint64_t inputs_received() const;
  const AsrPipeline& pipeline() const { return *pipeline_; }
  // For counters that are refreshed when read (the echo canceller's); only on the processing thread.
  AsrPipeline& pipeline_mut() { return *pipeline_; }

  static nadine::Utterance to_message(const UtteranceEvent& u, Nanos stamp);
  static nadine::VoiceActivity to_message(const VoiceActivityEvent& v);
  static audio::AudioChunk from_message(const nadine::AudioChunk& m);
  // "started", "viseme", "finished", "interrupted"; anything else is ignored (empty).
  static std::optional<RobotSpeechState> parse_robot_speech_state(const std::string& state);

 private:
  struct Faces {
    std::uint16_t camera_id;
    std::vector<FaceBearing> faces;
  };
  struct UserStateInput {
    std::string user_id;
    bool present;
    bool active;
  };
  struct Typed {
    std::string text, user_id;
  };
  struct FarEnd {
    audio::AudioChunk chunk;
  };
  using Input = std::variant<audio::AudioChunk, FarEnd, RobotSpeechState, Faces, UserStateInput, Typed>;

  AsrAdapter(std::unique_ptr<AsrPipeline> pipeline, const Clock& clock);
  void enqueue(Input input);
  void publish(std::vector<AsrEvent>&& events);

  std::unique_ptr<AsrPipeline> pipeline_;
  const Clock& clock_;
  std::unique_ptr<dds::Publisher<nadine::VoiceActivity>> activity_;
  std::unique_ptr<dds::Publisher<nadine::Utterance>> utterances_;
  std::unique_ptr<dds::Subscriber<nadine::AudioChunk>> audio_;
  std::unique_ptr<dds::Subscriber<nadine::AudioChunk>> audio_out_;  // only with an echo canceller
  std::unique_ptr<dds::Subscriber<nadine::RobotSpeech>> robot_speech_;
  std::unique_ptr<dds::Subscriber<nadine::FaceArray>> faces_;
  std::unique_ptr<dds::Subscriber<nadine::UserState>> users_;

  // Faces per camera, with the audio time they arrived at; merged for attribution.
  std::map<std::uint16_t, std::pair<Nanos, std::vector<FaceBearing>>> faces_by_camera_;

  mutable std::mutex inbox_mutex_;
  std::condition_variable inbox_ready_;
  std::deque<Input> inbox_;
  std::uint64_t inputs_received_ = 0;
  std::uint64_t dropped_ = 0;
  std::uint64_t published_utterances_ = 0;
  std::uint64_t published_activity_ = 0;
};

}  // namespace nadine::asr
