#pragma once
// Turns frame decisions into utterances: onset after `onset_ms` of continuous speech (keeping
// `preroll_ms` of audio before it, so first consonants are not clipped), end of turn after
// `end_silence_ms` of silence, utterances shorter than `min_utterance_ms` of speech dropped as
// noise, and a forced end at `max_utterance_ms`. Times are audio time (frame stamps), never wall time.
#include <cstdint>
#include <deque>
#include <vector>

#include "nadine/common/clock.h"

namespace nadine::asr {

struct EndpointerConfig {
  std::uint32_t frame_ms = 20;
  std::uint32_t onset_ms = 100;
  std::uint32_t preroll_ms = 300;
  std::uint32_t end_silence_ms = 600;
  std::uint32_t min_utterance_ms = 300;
  std::uint32_t max_utterance_ms = 15000;
};

class Endpointer {
 public:
  struct Step {
    bool started = false;    // onset confirmed on this frame
    bool ended = false;      // end of turn on this frame (silence, or max length when `forced`)
    bool forced = false;
    bool discarded = false;  // ended, but too little speech: not an utterance
    // Audio to append to the utterance: pre-roll plus the onset run when it starts, then each frame.
    std::vector<float> audio;
  };

  explicit Endpointer(EndpointerConfig config);

  // `stamp` is the time of the frame's first sample; frames are contiguous.
  Step push(const float* frame, std::size_t count, Nanos stamp, bool speech);
  // Ends the current utterance now (the robot started talking over it, the stream ended).
  Step finish_now();
  void reset();

  bool in_utterance() const { return in_utterance_; }
  Nanos utterance_start() const { return speech_start_; }  // first speech frame
  Nanos speech_end() const { return speech_end_; }         // end of the last speech frame
  const EndpointerConfig& config() const { return config_; }
  // Trailing silence in the open turn so far.
  Nanos silence() const { return silence_; }
  // The silence that ends the current pause (the end-of-turn decision); back to `end_silence_ms`
  // at the next speech frame and at every onset.
  void set_end_silence(Nanos silence) { end_silence_ = silence; }
  Nanos end_silence() const { return end_silence_; }

 private:
  struct Frame {
    std::vector<float> samples;
    Nanos stamp;
    bool speech;
  };

  EndpointerConfig config_;
  std::size_t onset_frames_, preroll_frames_;
  std::deque<Frame> recent_;  // idle: the last pre-roll + onset frames
  std::size_t speech_run_ = 0;
  bool in_utterance_ = false;
  Nanos speech_start_ = 0;
  Nanos speech_end_ = 0;
  Nanos silence_ = 0;  // trailing silence in the utterance so far
  Nanos end_silence_;  // silence that ends this pause
};

}  // namespace nadine::asr
