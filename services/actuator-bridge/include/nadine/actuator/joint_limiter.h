#pragma once
// Per-joint limiter in normalised units, run once per control tick with a fixed tick period.
// Whatever the target (NaN, ±inf, jumps, reversals, floods), the output obeys, every tick:
//   lower ≤ q ≤ upper,   |q_k − q_{k−1}| ≤ v_max·dt,   |v_k − v_{k−1}| ≤ a_max·dt
// with v_k = (q_k − q_{k−1})/dt. Braking uses the exact discrete stopping distance, so the joint
// stops at the target (and never runs into a position limit) without violating the acceleration
// bound; the invariant "it can always still stop inside [lower, upper]" holds from any state the
// limiter itself produced.
#include <limits>

namespace nadine::actuator {

struct JointLimits {
  double lower = -1.0;
  double upper = 1.0;
  double max_velocity = 1.0;      // units/s, > 0
  double max_acceleration = 10.0; // units/s², > 0
};

struct LimiterStep {
  double target = 0.0;     // the target actually aimed at (clamped; last finite one for NaN/inf)
  double commanded = 0.0;  // the new position
  double velocity = 0.0;   // (commanded − previous)/dt
  bool limited = false;    // the target was clamped or rejected, or the rate limits held it back
};

class JointLimiter {
 public:
  static constexpr double kNoCap = std::numeric_limits<double>::infinity();

  JointLimiter(JointLimits limits, double dt, double initial);

  // One tick toward `target`; `velocity_cap` lowers the velocity limit (safe-pose ramps). A lower
  // cap than the current speed is reached by braking at the acceleration limit, never by a jump.
  LimiterStep step(double target, double velocity_cap = kNoCap);

  // Where the joint comes to rest if it brakes as hard as allowed from now.
  double stopping_point() const;
  // Puts the joint at rest at `position` (clamped): after a relaxed e-stop or a reconfigure.
  void reset(double position);

  double position() const { return position_; }
  double velocity() const { return velocity_; }
  double last_target() const { return last_target_; }
  const JointLimits& limits() const { return limits_; }
  double dt() const { return dt_; }

  // The largest speed from which the joint can still stop within `distance` (discrete ticks).
  double braking_speed(double distance) const;
  // Distance covered while braking from `speed` to rest, tick by tick.
  double stopping_distance(double speed) const;

 private:
  JointLimits limits_;
  double dt_;
  double position_;
  double velocity_ = 0.0;
  double last_target_;
};

}  // namespace nadine::actuator
