#pragma once
// The measured rate of one topic, as `nadine spy hz` and `nadine spy list` print it. Samples of
// the first second after the first one are not counted: on a new subscription DDS delivers the
// writers' kept history at once (transient-local topics) and publishers often start with a burst,
// neither of which is the topic's rate. After that the rate is taken over a sliding window of
// receive times, from the intervals between samples (so 10 Hz reads 10.0, not 9 or 11 depending
// on where a second boundary falls), with min, max and standard deviation of the intervals.
// Thread safe: DDS callbacks add samples while the printer reads. Time comes from the injected
// Clock, so tests replay any timing exactly.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>

#include "nadine/common/clock.h"

namespace nadine::spy {

struct RateMeterOptions {
  Nanos warmup = kNanosPerSecond;      // after the first sample: not counted
  Nanos window = 5 * kNanosPerSecond;  // the rate is over the samples of the last `window`
};

struct RateReading {
  bool any = false;               // a sample has been received at all
  bool warming_up = false;        // still within the first `warmup` after the first sample
  std::uint64_t not_counted = 0;  // samples of the warm-up
  std::size_t samples = 0;        // counted samples in the window
  std::optional<double> hz;       // needs two samples in the window
  double min_interval_s = 0, max_interval_s = 0, stddev_interval_s = 0;
  double span_s = 0;  // from the window's first counted sample to its last
  double window_s = 0;
};

class RateMeter {
 public:
  explicit RateMeter(const Clock& clock, RateMeterOptions options = {});
  // One received sample, at the clock's now.
  void on_sample();
  // The reading at the clock's now.
  RateReading read() const;

 private:
  void drop_old(Nanos now) const;
  const Clock& clock_;
  RateMeterOptions options_;
  mutable std::mutex mutex_;
  std::optional<Nanos> first_;
  std::uint64_t not_counted_ = 0;
  mutable std::deque<Nanos> times_;  // counted receive times within the window
};

// "10.02 Hz", or what stands instead: "no samples", "warming up", "0 Hz" (none in the window),
// "< 0.20 Hz" (one in the window).
std::string format_rate(const RateReading& r);

}  // namespace nadine::spy
