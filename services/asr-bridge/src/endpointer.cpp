#include "nadine/asr/endpointer.h"

#include <algorithm>

namespace nadine::asr {
namespace {
std::size_t frames_for(std::uint32_t ms, std::uint32_t frame_ms) { return (ms + frame_ms - 1) / frame_ms; }
}  // namespace

Endpointer::Endpointer(EndpointerConfig config)
    : config_(config),
      onset_frames_(std::max<std::size_t>(1, frames_for(config.onset_ms, config.frame_ms))),
      preroll_frames_(frames_for(config.preroll_ms, config.frame_ms)),
      end_silence_(millis(config.end_silence_ms)) {}

void Endpointer::reset() {
  recent_.clear();
  speech_run_ = 0;
  in_utterance_ = false;
  speech_start_ = speech_end_ = silence_ = 0;
  end_silence_ = millis(config_.end_silence_ms);
}

Endpointer::Step Endpointer::push(const float* frame, std::size_t count, Nanos stamp, bool speech) {
  Step step;
  const Nanos duration = millis(config_.frame_ms);
  if (!in_utterance_) {
    recent_.push_back(Frame{std::vector<float>(frame, frame + count), stamp, speech});
    speech_run_ = speech ? speech_run_ + 1 : 0;
    if (speech_run_ >= onset_frames_) {
      in_utterance_ = true;
      step.started = true;
      const std::size_t run_begin = recent_.size() - speech_run_;
      speech_start_ = recent_[run_begin].stamp;
      speech_end_ = stamp + duration;
      silence_ = 0;
      end_silence_ = millis(config_.end_silence_ms);
      const std::size_t first = run_begin > preroll_frames_ ? run_begin - preroll_frames_ : 0;
      for (std::size_t i = first; i < recent_.size(); ++i)
        step.audio.insert(step.audio.end(), recent_[i].samples.begin(), recent_[i].samples.end());
      recent_.clear();
      speech_run_ = 0;
    } else {
      while (recent_.size() > preroll_frames_ + onset_frames_) recent_.pop_front();
    }
    return step;
  }

  step.audio.assign(frame, frame + count);
  if (speech) {
    speech_end_ = stamp + duration;
    silence_ = 0;
    end_silence_ = millis(config_.end_silence_ms);
  } else {
    silence_ += duration;
  }
  if (silence_ >= end_silence_) {
    step.ended = true;
  } else if (stamp + duration - speech_start_ >= millis(config_.max_utterance_ms)) {
    step.ended = true;
    step.forced = true;
  }
  if (step.ended) {
    step.discarded = speech_end_ - speech_start_ < millis(config_.min_utterance_ms);
    in_utterance_ = false;
  }
  return step;
}

Endpointer::Step Endpointer::finish_now() {
  Step step;
  if (!in_utterance_) return step;
  step.ended = true;
  step.forced = true;
  step.discarded = speech_end_ - speech_start_ < millis(config_.min_utterance_ms);
  in_utterance_ = false;
  recent_.clear();
  speech_run_ = 0;
  return step;
}

}  // namespace nadine::asr
