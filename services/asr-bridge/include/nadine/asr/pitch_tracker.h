#pragma once
// A YIN pitch tracker (de Cheveigné & Kawahara 2002: cumulative-mean-normalised difference, absolute
// threshold, parabolic refinement) over the 16 kHz frames of a turn. It keeps one f0 value per
// frame for the last `history_ms` of audio, so the end-of-turn decision can ask how the pitch moved
// over the last voiced stretch before a pause: falling (a finished statement) or level/rising
// (more to come, or a question).
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "nadine/common/clock.h"

namespace nadine::asr {

struct PitchConfig {
  double min_hz = 70;            // lowest f0 searched (sets the lag range)
  double max_hz = 400;           // highest f0 searched
  double yin_threshold = 0.15;   // d'(tau) below this is a period (YIN's absolute threshold)
  std::uint32_t window_ms = 400; // the voiced stretch before the pause whose trend is judged
  std::uint32_t min_voiced_ms = 120;  // less voiced audio than this in the window: no verdict
  double falling_st_per_s = -4;  // slope at or below this (semitones per second): falling
  double rising_st_per_s = 4;    // at or above this: rising; between: level
};

enum class PitchTrend { kUnknown, kFalling, kLevel, kRising };
const char* to_string(PitchTrend trend);

struct PitchSummary {
  PitchTrend trend = PitchTrend::kUnknown;
  double slope_st_per_s = 0;  // least-squares slope of the voiced frames, semitones per second
  double voiced_ms = 0;       // voiced audio in the window
  double median_hz = 0;
};

class PitchTracker {
 public:
  PitchTracker(PitchConfig config, std::uint32_t sample_rate);

  // One frame of a turn (contiguous frames; `stamp` = its first sample). Returns the frame's f0 in
  // Hz, or nullopt when unvoiced.
  std::optional<double> push(const float* frame, std::size_t count, Nanos stamp);
  // The trend of the voiced frames in the `window_ms` before `until` (normally the end of speech).
  PitchSummary summary(Nanos until) const;
  void reset();

  // YIN on one analysis window, exposed for tests: f0 in Hz or nullopt.
  std::optional<double> estimate(const float* samples, std::size_t count) const;

 private:
  struct Point {
    Nanos stamp;
    double hz;  // 0 = unvoiced
  };
  PitchConfig config_;
  std::uint32_t rate_;
  std::size_t min_lag_, max_lag_;
  std::vector<float> recent_;     // the last analysis window of audio
  std::deque<Point> track_;
  mutable std::vector<double> diff_;
};

}  // namespace nadine::asr
