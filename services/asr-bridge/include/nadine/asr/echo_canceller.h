#pragma once
// Acoustic echo cancellation: removes the robot's own voice (the far end, speech/audio_out) from
// the microphone (the near end) with webrtc-audio-processing's AEC, so the user can be heard over
// the robot (barge-in).
//
// Far-end chunks are converted to 16 kHz mono and queued as they arrive; every 10 ms microphone
// frame first hands the AEC the far-end frame due for it (silence when the robot is quiet), then
// is processed, so render and capture advance together on the microphone's time line. Which frame
// is due (`align`):
//  - stamps (default): the one whose play time (speech/audio_out stamp) equals the microphone
//    frame's capture time (sensor/audio_chunk stamp). Both are monotonic nanoseconds, so this
//    needs animation-engine and the microphone's sensor-gateway on the same host; what remains is
//    the sound card and the room, which WebRTC's delay-agnostic estimator and extended filter
//    absorb. Far-end audio already past when it arrives is dropped (counted as late).
//  - arrival: the oldest queued frame, whatever its stamp (for clocks that cannot be compared);
//    the AEC then also has to absorb the transport delay and its jitter.
// The queue is bounded (`max_far_end_ms`): the oldest far-end audio is dropped (counted) instead
// of growing without end when the microphone stops.
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nadine/asr/resampler.h"
#include "nadine/audio/audio_chunk.h"
#include "nadine/common/result.h"

namespace nadine::asr {

struct EchoCancelConfig {
  // auto: on when the build has webrtc-audio-processing, else off; on: required (start fails
  // without it); off: gating alone.
  std::string mode = "auto";
  std::string suppression = "low";       // low | moderate | high (WebRTC's non-linear suppressor)
  std::string align = "stamps";          // stamps | arrival (see above)
  std::uint32_t stream_delay_ms = 0;     // loudspeaker-to-microphone delay hint (the estimator refines it)
  bool delay_agnostic = true;            // WebRTC estimates the delay itself
  bool extended_filter = true;           // longer echo tail (128 ms instead of 48 ms), more robust
  std::uint32_t max_far_end_ms = 1000;   // far-end audio queued at most; older audio is dropped
  double far_end_active_dbfs = -60.0;    // a far-end frame above this counts as "robot audible" (ERLE)
  double min_erle_db = 12.0;             // converged once ~1 s of the robot's voice is cancelled this well
};

// Whether this build links webrtc-audio-processing's AEC.
bool echo_cancellation_available();
// True when `config.mode` asks for the canceller in this build (auto resolves here).
bool echo_cancellation_wanted(const EchoCancelConfig& config);

class EchoCanceller {
 public:
  static constexpr std::uint32_t kSampleRate = 16000;
  static constexpr std::size_t kFrame = kSampleRate / 100;  // 10 ms

  struct Stats {
    std::uint64_t frames = 0;             // 10 ms microphone frames processed
    std::uint64_t far_end_frames = 0;     // 10 ms far-end frames fed from the queue
    std::uint64_t silent_far_frames = 0;  // frames fed as silence (queue empty: the robot is quiet)
    std::uint64_t dropped_far_frames = 0; // far-end frames dropped: queue full, or (stamps) arrived too late
    std::uint64_t errors = 0;             // WebRTC refused a frame (that frame passes unchanged)
    // Energies of the microphone before and after cancellation over frames in which the far end
    // was audible (`far_end_active_dbfs`): 10 log10(in / out) is the echo return loss enhancement
    // while only the robot speaks (user speech at the same time lowers it).
    std::uint64_t active_frames = 0;
    double active_in_energy = 0, active_out_energy = 0;
    std::optional<double> erle_db() const;
    // WebRTC's own long-term average ERLE (dB), when it reports one.
    std::optional<int> webrtc_erle_db;
    std::optional<int> webrtc_delay_ms;  // median estimated delay, when delay logging has one
  };

  // kUnavailable when the build has no webrtc-audio-processing; kInternal when WebRTC refuses.
  static Result<std::unique_ptr<EchoCanceller>> create(const EchoCancelConfig& config);
  virtual ~EchoCanceller() = default;

  // A far-end chunk (any rate 8-192 kHz, any channel count: mean of the channels). A chunk of
  // another format restarts the far-end resampler.
  void on_far_end(const audio::AudioChunk& chunk);
  // Cleans `count` samples (a multiple of kFrame) of 16 kHz mono, int16-scaled, in place;
  // `stamp` is the capture time of the first one (used by align: stamps).
  void process(float* samples, std::size_t count, Nanos stamp);
  // Forgets queued far-end audio (the microphone stream restarted).
  void reset_far_end();
  // align: arrival only: drops `duration` of the oldest far-end audio (microphone chunks were
  // lost: the robot audio they would have met must not meet later ones). Counted as dropped.
  void skip_far_end(Nanos duration);

  // Counters; the WebRTC figures are refreshed by this call.
  Stats stats();
  std::size_t queued_far_frames() const { return far_.size() / kFrame; }
  // True once the echo return loss enhancement, smoothed over about 1 s of audible far end, has
  // reached `min_erle_db` after at least 1 s of it, until the far end has been silent for 1 s:
  // then the next stretch of the robot's voice must converge again. Until then barge-in must not
  // be trusted to the canceller: an unconverged filter leaves the echo almost whole, and after a
  // pause WebRTC's first second of the robot's voice was cancelled poorly (a false barge-in was
  // seen at the start of a greeting that followed 10 s of silence).
  bool converged() const { return converged_; }
  // End of the play time of the last far-end chunk received (its stamp + duration); -1 before any.
  Nanos far_end_played_until() const { return far_seen_ ? far_next_stamp_ : -1; }
  // Whether the far-end frame fed with the last microphone frame was audible.
  bool far_end_active() const { return last_far_active_; }
  const EchoCancelConfig& config() const { return config_; }

 protected:
  explicit EchoCanceller(EchoCancelConfig config) : config_(std::move(config)) {}
  // The WebRTC calls: one 10 ms far-end frame, then one 10 ms capture frame cleaned in place.
  virtual bool render(const std::int16_t* far, std::size_t count) = 0;
  virtual bool capture(std::int16_t* near, std::size_t count) = 0;
  virtual void library_metrics(Stats& stats) = 0;

 private:
  EchoCancelConfig config_;
  std::unique_ptr<Resampler> far_resampler_;
  audio::AudioFormat far_format_{};
  std::vector<float> far_mono_, far_16k_;
  void take_far_frame(std::int64_t at, std::int16_t* out);
  void trim_far_queue();

  std::deque<float> far_;  // 16 kHz mono, oldest first
  // align: stamps: the 16 kHz sample index (stamp * 16000 / 1e9) of far_.front(), and of the next
  // sample the far-end resampler will produce (its stream restarts when stamps jump).
  std::int64_t far_head_ = 0;
  std::int64_t far_stream_next_ = 0;
  Nanos far_next_stamp_ = 0;
  bool far_seen_ = false;
  double recent_in_ = 0, recent_out_ = 0;  // smoothed energies of active frames (time constant 1 s)
  bool converged_ = false;
  static constexpr std::uint64_t kPauseFrames = 100;  // 1 s of silent far end: converge again
  std::uint64_t far_silent_run_ = 0;      // consecutive silent far-end frames
  std::uint64_t burst_active_frames_ = 0; // audible far-end frames since the last pause
  bool last_far_active_ = false;
  Stats stats_;
};

}  // namespace nadine::asr
