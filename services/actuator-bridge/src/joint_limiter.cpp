#include "nadine/actuator/joint_limiter.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace nadine::actuator {
namespace {

double clamp_finite(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

}  // namespace

JointLimiter::JointLimiter(JointLimits limits, double dt, double initial) : limits_(limits), dt_(dt) {
  assert(dt > 0 && limits.lower <= limits.upper && limits.max_velocity > 0 && limits.max_acceleration > 0);
  const double start = std::isfinite(initial) ? initial : 0.5 * (limits.lower + limits.upper);
  position_ = clamp_finite(start, limits_.lower, limits_.upper);
  last_target_ = position_;
}

// Braking from speed v: this tick moves v·dt, each later tick a·dt² less, until rest. With
// v = (n + f)·a·dt (n whole, 0 < f ≤ 1) the distance is a·dt²·(n + 1)(n/2 + f).
double JointLimiter::stopping_distance(double speed) const {
  const double s = std::abs(speed);
  const double unit = limits_.max_acceleration * dt_ * dt_;
  if (s <= 0) return 0.0;
  const double k = s / (limits_.max_acceleration * dt_);
  double n = std::ceil(k) - 1.0;
  if (n < 0) n = 0;
  const double f = k - n;
  return unit * (n + 1.0) * (0.5 * n + f);
}

double JointLimiter::braking_speed(double distance) const {
  if (!(distance > 0)) return 0.0;
  const double unit = limits_.max_acceleration * dt_ * dt_;
  const double d = distance / unit;
  // Largest whole n with n(n+1)/2 ≤ d, then the fraction f that uses up the rest.
  double n = std::floor((-1.0 + std::sqrt(1.0 + 8.0 * d)) / 2.0);
  if (n < 0) n = 0;
  while ((n + 1.0) * (n + 2.0) / 2.0 <= d) n += 1.0;  // guard against rounding in the sqrt
  while (n > 0 && n * (n + 1.0) / 2.0 > d) n -= 1.0;
  double f = d / (n + 1.0) - 0.5 * n;
  f = clamp_finite(f, 0.0, 1.0);
  return (n + f) * limits_.max_acceleration * dt_;
}

double JointLimiter::stopping_point() const {
  if (velocity_ == 0) return position_;
  // The current velocity was already applied this tick; braking starts at |v| − a·dt.
  const double next = std::max(0.0, std::abs(velocity_) - limits_.max_acceleration * dt_);
  const double d = stopping_distance(next);
  return clamp_finite(position_ + (velocity_ > 0 ? d : -d), limits_.lower, limits_.upper);
}

void JointLimiter::reset(double position) {
  if (std::isfinite(position)) position_ = clamp_finite(position, limits_.lower, limits_.upper);
  velocity_ = 0.0;
  last_target_ = position_;
}

LimiterStep JointLimiter::step(double target, double velocity_cap) {
  LimiterStep out;
  bool limited = false;
  if (!std::isfinite(target)) {
    target = last_target_;
    limited = true;
  }
  const double clamped = clamp_finite(target, limits_.lower, limits_.upper);
  if (clamped != target) limited = true;
  last_target_ = clamped;

  const double a_dt = limits_.max_acceleration * dt_;
  double cap = limits_.max_velocity;
  if (velocity_cap >= 0 && velocity_cap < cap) cap = velocity_cap;  // NaN caps are ignored

  // Hard bounds: acceleration from the last velocity, and "can still stop before either end".
  double lo = std::max(velocity_ - a_dt, -braking_speed(position_ - limits_.lower));
  double hi = std::min(velocity_ + a_dt, braking_speed(limits_.upper - position_));
  lo = std::max(lo, -limits_.max_velocity);
  hi = std::min(hi, limits_.max_velocity);
  // Soft bound: the cap, approached by braking when the joint is faster than it.
  const double lo_cap = std::max(lo, -cap);
  const double hi_cap = std::min(hi, cap);
  if (lo_cap <= hi_cap) {
    lo = lo_cap;
    hi = hi_cap;
  } else if (velocity_ > 0) {
    hi = lo;
  } else {
    lo = hi;
  }
  if (lo > hi) lo = hi = 0.5 * (lo + hi);  // only reachable through rounding

  // Desired: reach the target this tick if allowed, otherwise go as fast as still lets us stop there.
  const double error = clamped - position_;
  const double toward = std::min(std::abs(error) / dt_, braking_speed(std::abs(error)));
  const double desired = error >= 0 ? toward : -toward;
  const double v = clamp_finite(desired, lo, hi);

  double next = position_ + v * dt_;
  next = clamp_finite(next, limits_.lower, limits_.upper);  // rounding backstop; the bounds already hold
  if (std::abs(error) <= 1e-12 && std::abs(v) <= 1e-12) next = clamped;

  out.velocity = (next - position_) / dt_;
  velocity_ = out.velocity;
  position_ = next;
  out.target = clamped;
  out.commanded = next;
  out.limited = limited || std::abs(next - clamped) > 1e-9;
  return out;
}

}  // namespace nadine::actuator
