#pragma once
// The `services:` section of the robot config: what `nadine up` launches and how. Read by
// `nadine up` and by the config check, the same reader for both.
#include <string>
#include <vector>

#include "nadine/common/config.h"

namespace nadine::cli {

struct LaunchItem {
  std::string name;               // an executable in build/bin, e.g. "affect-engine"
  std::vector<std::string> args;  // extra arguments after --config FILE [--domain N]
  bool restart = true;
};

struct LaunchPlan {
  int grace_ms = 5000;                // SIGTERM, then SIGKILL after this long
  std::string knowledge = "knowledge";  // loaded into memory-store after start, relative to the config file
  bool knowledge_set = false;         // the section names one (a missing folder is then reported)
  std::vector<LaunchItem> launch;
};

// Reads `services` in full (finish(): an unknown key is a ConfigError naming it).
LaunchPlan read_launch_plan(ConfigNode services);

}  // namespace nadine::cli
