#pragma once
// DDS publisher of the simulator's joint state (the only DDS code of actuator-sim).
#include <memory>

#include "nadine/actuator_sim/actuator_simulator.h"
#include "nadine/common/result.h"

namespace nadine::actuator_sim {

class SimStatePublisher {
 public:
  // Joins DDS `domain` (loopback-only profiles unless exported) as participant "actuator-sim".
  static Result<std::unique_ptr<SimStatePublisher>> create(int domain);
  ~SimStatePublisher();
  // One sample: per joint target = commanded device target, commanded = device output, measured =
  // simulated position (all normalised), limited = a command outside the joint's range arrived.
  bool publish(const ActuatorSimulator& sim);

 private:
  SimStatePublisher();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nadine::actuator_sim
