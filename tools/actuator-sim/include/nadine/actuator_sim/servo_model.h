#pragma once
// A hobby or smart servo as a rate-limited first-order system on its device input u:
//   dx/dt = clamp((u − x)/τ, −ω_max, ω_max)
// with a dead band (no motion while |u − x| is inside it) and an optional transport delay (one
// PWM period for pulse servos: the servo sees a new pulse width only at the next pulse).
#include <deque>

namespace nadine::actuator_sim {

struct ServoParams {
  double tau_s = 0.04;         // time constant, 30–80 ms for hobby servos
  double max_rate = 3000.0;    // device units/s (datasheet speed, e.g. 0.12 s/60° ≈ 500°/s)
  double dead_band = 0.0;      // device units
  double delay_s = 0.0;        // transport delay
};

class ServoModel {
 public:
  ServoModel(ServoParams params, double initial) : params_(params), position_(initial) {}

  // Advances by dt with input u; unpowered servos do not move (no holding torque, no friction model).
  void step(double u, bool powered, double dt);
  double position() const { return position_; }
  void set_position(double x) { position_ = x; }

 private:
  ServoParams params_;
  double position_;
  std::deque<std::pair<double, bool>> delay_line_;  // (u, powered) per step, oldest first
  double delayed_time_ = 0.0;
};

}  // namespace nadine::actuator_sim
