#pragma once
// The simulator's DDS topic lives in the shared table; this alias keeps the simulator's name for it.
#include "nadine/dds/topics.h"

namespace nadine::actuator_sim {

inline const dds::TopicSpec& kSimActuatorState = dds::topics::kSimActuatorState;

}  // namespace nadine::actuator_sim
