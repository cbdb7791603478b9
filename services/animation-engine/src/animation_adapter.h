#pragma once
// The DDS binding of the animation engine: dialogue/robot_response, affect/state,
// perception/user_state, dialogue/agent_status in; control/animation_frame, speech/robot_speech,
// speech/audio_out out. Only this file pair includes vendor headers.
#include <nadine/common/result.h>

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>

#include "nadine/animation/animation_engine.h"
#include "nadine/dds/endpoint.h"

namespace nadine::animation {

class AnimationAdapter {
 public:
  static Result<std::unique_ptr<AnimationAdapter>> create(std::shared_ptr<dds::Participant> participant,
                                                          AnimationEngine& engine);
  ~AnimationAdapter();

  // Publishes what one tick produced (called from the frame loop).
  void publish(const TickResult& result);

  // Converters, public for tests.
  static ResponseSegment to_segment(const nadine::RobotResponse& r);
  static AffectInput to_affect(const nadine::AffectState& s);
  static UserUpdate to_user(const nadine::UserState& s);
  static std::optional<AgentState> to_agent_state(const std::string& state);

 private:
  explicit AnimationAdapter(AnimationEngine& engine);
  void synthesis_loop();

  AnimationEngine& engine_;
  std::unique_ptr<dds::Publisher<nadine::AnimationFrame>> frames_;
  std::unique_ptr<dds::Publisher<nadine::RobotSpeech>> speech_;
  std::unique_ptr<dds::Publisher<nadine::AudioChunk>> audio_;
  std::unique_ptr<dds::Subscriber<nadine::RobotResponse>> responses_;
  std::unique_ptr<dds::Subscriber<nadine::AffectState>> affect_;
  std::unique_ptr<dds::Subscriber<nadine::UserState>> users_;
  std::unique_ptr<dds::Subscriber<nadine::AgentStatus>> status_;
  std::unique_ptr<dds::Subscriber<nadine::Utterance>> utterances_;
  nadine::AnimationFrame frame_msg_;  // channel names filled once, values per tick

  // Segments are synthesised on this thread, not on the DDS listener thread.
  std::mutex queue_mutex_;
  std::condition_variable queue_ready_;
  std::deque<ResponseSegment> queue_;
  bool stopping_ = false;
  std::thread worker_;
};

}  // namespace nadine::animation
