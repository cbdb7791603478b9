#pragma once
// Keeps the robot from hearing itself: while speech/robot_speech says the robot talks (and for a
// tail after it stops, for room echo and playback latency), audio is not allowed to open a user
// turn. Events are placed on the audio time line when they arrive (the end of the audio processed
// so far), so the gate never compares clocks of different processes. With the echo canceller on
// (echo_canceller.h) gated audio is not thrown away but must clear a stricter threshold
// (`barge_in_margin_db`), so the user can talk over the robot; without it gated audio is ignored.
#include <cstdint>

#include "nadine/common/clock.h"

namespace nadine::asr {

enum class RobotSpeechState { kStarted, kViseme, kFinished, kInterrupted };

struct SelfVoiceConfig {
  bool enabled = true;
  std::uint32_t tail_ms = 300;       // still gated this long after finished/interrupted
  std::uint32_t lead_ms = 200;       // a turn that opened this shortly before "started" was the robot
  std::uint32_t max_gate_ms = 30000; // a lost "finished" must not leave the robot deaf for ever
  double barge_in_margin_db = 10.0;  // with echo cancellation: extra dB a gated frame needs to be speech
};

class SelfVoiceGate {
 public:
  explicit SelfVoiceGate(SelfVoiceConfig config) : config_(config) {}

  // Returns true when this event starts the robot's speech (a turn in progress must be settled).
  bool on_robot_speech(RobotSpeechState state, Nanos audio_now);
  // Whether audio from `start` to `end` is the robot's (call in stream order).
  bool gated(Nanos start, Nanos end);
  // The audio time line jumped from `old_now` to `new_now` (first chunk, a gap, a restarted
  // source): moves the gate's times along, so a jump neither expires nor extends it.
  void rebase(Nanos old_now, Nanos new_now);
  bool robot_speaking() const { return speaking_; }
  Nanos started_at() const { return started_at_; }
  // Times the gate opened because "finished" never came.
  std::uint64_t expired() const { return expired_; }
  const SelfVoiceConfig& config() const { return config_; }

 private:
  SelfVoiceConfig config_;
  bool speaking_ = false;
  Nanos started_at_ = 0;
  Nanos gated_until_ = 0;
  std::uint64_t expired_ = 0;
};

}  // namespace nadine::asr
