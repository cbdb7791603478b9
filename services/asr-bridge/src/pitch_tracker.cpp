#include "nadine/asr/pitch_tracker.h"

#include <algorithm>
#include <cmath>

namespace nadine::asr {

const char* to_string(PitchTrend trend) {
  switch (trend) {
    case PitchTrend::kFalling: return "falling";
    case PitchTrend::kLevel: return "level";
    case PitchTrend::kRising: return "rising";
    case PitchTrend::kUnknown: break;
  }
  return "unknown";
}

PitchTracker::PitchTracker(PitchConfig config, std::uint32_t sample_rate)
    : config_(config),
      rate_(sample_rate),
      min_lag_(static_cast<std::size_t>(std::floor(sample_rate / config.max_hz))),
      max_lag_(static_cast<std::size_t>(std::ceil(sample_rate / config.min_hz))) {}

void PitchTracker::reset() {
  recent_.clear();
  track_.clear();
}

std::optional<double> PitchTracker::estimate(const float* x, std::size_t count) const {
  // The integration window is what is left after the longest lag; it must hold a full period.
  if (count < 2 * max_lag_ + 2) return std::nullopt;
  const std::size_t window = count - max_lag_ - 1;
  double energy = 0;
  for (std::size_t i = 0; i < count; ++i) energy += static_cast<double>(x[i]) * x[i];
  if (energy / static_cast<double>(count) < 1e-7) return std::nullopt;  // below ~ -70 dBFS: silence
  diff_.assign(max_lag_ + 2, 0.0);
  for (std::size_t tau = 1; tau <= max_lag_ + 1; ++tau) {
    double d = 0;
    for (std::size_t j = 0; j < window; ++j) {
      const double delta = static_cast<double>(x[j]) - x[j + tau];
      d += delta * delta;
    }
    diff_[tau] = d;
  }
  // Cumulative-mean normalisation: d'(tau) = d(tau) * tau / sum_{1..tau} d.
  diff_[0] = 1;
  double running = 0;
  for (std::size_t tau = 1; tau <= max_lag_ + 1; ++tau) {
    running += diff_[tau];
    diff_[tau] = running > 0 ? diff_[tau] * static_cast<double>(tau) / running : 1;
  }
  std::size_t best = 0;
  for (std::size_t tau = std::max<std::size_t>(min_lag_, 2); tau <= max_lag_; ++tau) {
    if (diff_[tau] < config_.yin_threshold) {
      while (tau + 1 <= max_lag_ && diff_[tau + 1] < diff_[tau]) ++tau;  // down to the local minimum
      best = tau;
      break;
    }
  }
  if (best == 0) return std::nullopt;  // no dip deep enough: unvoiced
  const double a = diff_[best - 1], b = diff_[best], c = diff_[best + 1];
  const double denom = a - 2 * b + c;
  const double shift = std::abs(denom) > 1e-12 ? std::clamp(0.5 * (a - c) / denom, -1.0, 1.0) : 0.0;
  return static_cast<double>(rate_) / (static_cast<double>(best) + shift);
}

std::optional<double> PitchTracker::push(const float* frame, std::size_t count, Nanos stamp) {
  // Analyse the frame together with the audio just before it, so a 20 ms frame still sees two
  // periods of the lowest pitch.
  const std::size_t needed = 2 * max_lag_ + 2;
  recent_.insert(recent_.end(), frame, frame + count);
  if (recent_.size() > std::max(needed, count))
    recent_.erase(recent_.begin(), recent_.end() - static_cast<std::ptrdiff_t>(std::max(needed, count)));
  const auto hz = estimate(recent_.data(), recent_.size());
  track_.push_back(Point{stamp, hz.value_or(0.0)});
  const Nanos keep = millis(config_.window_ms) * 4;
  while (!track_.empty() && stamp - track_.front().stamp > keep) track_.pop_front();
  return hz;
}

PitchSummary PitchTracker::summary(Nanos until) const {
  PitchSummary s;
  const Nanos from = until - millis(config_.window_ms);
  std::vector<std::pair<double, double>> points;  // (seconds, semitones re 100 Hz)
  std::vector<double> hz;
  Nanos frame = 0;
  for (std::size_t i = 0; i < track_.size(); ++i) {
    if (i + 1 < track_.size()) frame = track_[i + 1].stamp - track_[i].stamp;
    const Point& p = track_[i];
    if (p.stamp < from || p.stamp >= until || p.hz <= 0) continue;
    points.emplace_back(to_seconds(p.stamp - from), 12.0 * std::log2(p.hz / 100.0));
    hz.push_back(p.hz);
  }
  s.voiced_ms = to_millis(frame) * static_cast<double>(points.size());
  if (points.size() < 3 || s.voiced_ms < config_.min_voiced_ms) return s;
  std::nth_element(hz.begin(), hz.begin() + static_cast<std::ptrdiff_t>(hz.size() / 2), hz.end());
  s.median_hz = hz[hz.size() / 2];
  // Octave errors (a period doubled or halved) would dominate a least-squares fit: keep the frames
  // within 7 semitones of the median.
  const double median_st = 12.0 * std::log2(s.median_hz / 100.0);
  std::erase_if(points, [&](const auto& p) { return std::abs(p.second - median_st) > 7.0; });
  if (points.size() < 3) return s;
  double mt = 0, mv = 0;
  for (const auto& [t, v] : points) {
    mt += t;
    mv += v;
  }
  mt /= static_cast<double>(points.size());
  mv /= static_cast<double>(points.size());
  double num = 0, den = 0;
  for (const auto& [t, v] : points) {
    num += (t - mt) * (v - mv);
    den += (t - mt) * (t - mt);
  }
  if (den <= 0) return s;
  s.slope_st_per_s = num / den;
  s.trend = s.slope_st_per_s <= config_.falling_st_per_s  ? PitchTrend::kFalling
            : s.slope_st_per_s >= config_.rising_st_per_s ? PitchTrend::kRising
                                                          : PitchTrend::kLevel;
  return s;
}

}  // namespace nadine::asr
