#include "nadine/asr/self_voice_gate.h"

#include <algorithm>

namespace nadine::asr {

bool SelfVoiceGate::on_robot_speech(RobotSpeechState state, Nanos audio_now) {
  if (!config_.enabled) return false;
  switch (state) {
    case RobotSpeechState::kStarted:
    case RobotSpeechState::kViseme: {  // a viseme without "started" means we missed it
      const bool starts = !speaking_;
      if (starts) started_at_ = audio_now;
      speaking_ = true;
      return starts;
    }
    case RobotSpeechState::kFinished:
    case RobotSpeechState::kInterrupted:
      if (speaking_) gated_until_ = std::max(gated_until_, audio_now + millis(config_.tail_ms));
      speaking_ = false;
      return false;
  }
  return false;
}

void SelfVoiceGate::rebase(Nanos old_now, Nanos new_now) {
  const Nanos shift = new_now - old_now;
  if (speaking_) started_at_ += shift;
  if (gated_until_ > old_now) {
    gated_until_ += shift;
  } else {
    gated_until_ = 0;
  }
}

bool SelfVoiceGate::gated(Nanos start, Nanos end) {
  if (!config_.enabled) return false;
  if (speaking_ && end - started_at_ > millis(config_.max_gate_ms)) {
    speaking_ = false;
    ++expired_;
  }
  return speaking_ || start < gated_until_;
}

}  // namespace nadine::asr
