#pragma once
// Small motion primitives shared by the layers: easing, timed fades, a critically damped
// follower, log-normal interval draws. All take time explicitly (seconds or nanoseconds), never a
// clock, so every layer is deterministic under a manual clock.
#include <nadine/common/clock.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace nadine::animation {

// s(x) = 3x² − 2x³ on [0,1] (expression.md §5.3).
inline double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

// A value that moves from where it is to a target over a duration with smoothstep easing.
class Fade {
 public:
  explicit Fade(double value = 0.0) : from_(value), to_(value) {}
  // Starts a transition from the current value at `now`. Zero duration jumps.
  void start(double target, Nanos duration, Nanos now) {
    from_ = value(now);
    to_ = target;
    start_ = now;
    duration_ = std::max<Nanos>(duration, 0);
  }
  void set(double value) { from_ = to_ = value; duration_ = 0; }
  double value(Nanos now) const {
    if (duration_ <= 0 || now >= start_ + duration_) return to_;
    if (now <= start_) return from_;
    return from_ + (to_ - from_) * smoothstep(static_cast<double>(now - start_) / static_cast<double>(duration_));
  }
  double target() const { return to_; }
  bool done(Nanos now) const { return duration_ <= 0 || now >= start_ + duration_; }

 private:
  double from_;
  double to_;
  Nanos start_ = 0;
  Nanos duration_ = 0;
};

// Critically damped second-order follower (no overshoot), advanced with the exact solution so it
// stays stable at any tick period. `time_constant_s` = 1/ω.
class CriticallyDamped {
 public:
  explicit CriticallyDamped(double value = 0.0) : x_(value) {}
  double step(double target, double dt_s, double time_constant_s) {
    if (time_constant_s <= 0.0 || dt_s <= 0.0) {
      if (time_constant_s <= 0.0) { x_ = target; v_ = 0.0; }
      return x_;
    }
    const double w = 1.0 / time_constant_s;
    const double e0 = x_ - target;
    const double k = v_ + w * e0;
    const double decay = std::exp(-w * dt_s);
    x_ = target + (e0 + k * dt_s) * decay;
    v_ = (v_ - w * k * dt_s) * decay;
    return x_;
  }
  void reset(double value) { x_ = value; v_ = 0.0; }
  double value() const { return x_; }
  double velocity() const { return v_; }

 private:
  double x_;
  double v_ = 0.0;
};

// First-order exponential smoothing toward a target.
inline double exp_smooth(double current, double target, double dt_s, double time_constant_s) {
  if (time_constant_s <= 0.0) return target;
  return current + (target - current) * (1.0 - std::exp(-dt_s / time_constant_s));
}

// Moves `current` toward `target` by at most max_rate·dt (max_rate ≤ 0: no limit).
inline double rate_limit(double current, double target, double max_rate, double dt_s) {
  if (max_rate <= 0.0) return target;
  const double step = max_rate * dt_s;
  return current + std::clamp(target - current, -step, step);
}

// A log-normal draw with the given arithmetic mean and shape σ (of the underlying normal), clamped.
inline double lognormal_with_mean(std::mt19937_64& rng, double mean, double sigma, double lo, double hi) {
  if (mean <= 0.0) return lo;
  const double mu = std::log(mean) - 0.5 * sigma * sigma;
  std::lognormal_distribution<double> dist(mu, sigma);
  return std::clamp(dist(rng), lo, hi);
}

inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

inline Nanos seconds_to_nanos(double s) { return static_cast<Nanos>(s * 1e9); }

}  // namespace nadine::animation
