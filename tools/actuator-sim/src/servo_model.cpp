#include "nadine/actuator_sim/servo_model.h"

#include <algorithm>
#include <cmath>

namespace nadine::actuator_sim {

void ServoModel::step(double u, bool powered, double dt) {
  if (params_.delay_s > 0) {
    delay_line_.emplace_back(u, powered);
    const auto steps = static_cast<std::size_t>(std::lround(params_.delay_s / dt));
    if (delay_line_.size() <= steps) return;  // nothing has reached the servo yet
    u = delay_line_.front().first;
    powered = delay_line_.front().second;
    delay_line_.pop_front();
  }
  if (!powered || !std::isfinite(u)) return;
  const double error = u - position_;
  if (std::abs(error) <= params_.dead_band) return;
  double rate = error / params_.tau_s;
  rate = std::clamp(rate, -params_.max_rate, params_.max_rate);
  double next = position_ + rate * dt;
  // Never step past the input (a first-order system does not overshoot).
  if ((error > 0 && next > u) || (error < 0 && next < u)) next = u;
  position_ = next;
}

}  // namespace nadine::actuator_sim
