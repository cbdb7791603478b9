#include "nadine/spy/rate_meter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace nadine::spy {

RateMeter::RateMeter(const Clock& clock, RateMeterOptions options) : clock_(clock), options_(options) {}

void RateMeter::on_sample() {
  const Nanos now = clock_.now();
  std::lock_guard lock(mutex_);
  if (!first_) first_ = now;
  if (now - *first_ < options_.warmup) {
    ++not_counted_;
    return;
  }
  times_.push_back(now);
  drop_old(now);
}

void RateMeter::drop_old(Nanos now) const {
  while (!times_.empty() && times_.front() <= now - options_.window) times_.pop_front();
}

RateReading RateMeter::read() const {
  const Nanos now = clock_.now();
  std::lock_guard lock(mutex_);
  RateReading r;
  r.any = first_.has_value();
  r.warming_up = first_ && now - *first_ < options_.warmup;
  r.not_counted = not_counted_;
  r.window_s = to_seconds(options_.window);
  drop_old(now);
  r.samples = times_.size();
  if (times_.size() < 2) return r;
  const double span = to_seconds(times_.back() - times_.front());
  r.span_s = span;
  const std::size_t intervals = times_.size() - 1;
  // Samples delivered in one batch share a receive time: a zero span has no rate.
  if (span > 0) r.hz = static_cast<double>(intervals) / span;
  const double mean = span / static_cast<double>(intervals);
  double min = INFINITY, max = 0, squares = 0;
  for (std::size_t i = 1; i < times_.size(); ++i) {
    const double dt = to_seconds(times_[i] - times_[i - 1]);
    min = std::min(min, dt);
    max = std::max(max, dt);
    squares += (dt - mean) * (dt - mean);
  }
  r.min_interval_s = min;
  r.max_interval_s = max;
  r.stddev_interval_s = std::sqrt(squares / static_cast<double>(intervals));
  return r;
}

std::string format_rate(const RateReading& r) {
  if (!r.any) return "no samples";
  if (r.warming_up) return "warming up";
  char text[32];
  if (!r.hz && r.samples == 0) return "0 Hz";
  if (!r.hz) {
    std::snprintf(text, sizeof text, "< %.2f Hz", r.window_s > 0 ? 1.0 / r.window_s : 0.0);
    return text;
  }
  std::snprintf(text, sizeof text, "%.2f Hz", *r.hz);
  return text;
}

}  // namespace nadine::spy
