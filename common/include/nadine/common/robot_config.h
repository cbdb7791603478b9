#pragma once
// The robot's config file (configs/default.yaml): one section per component. This file knows the
// section names and the `robot:` section every service shares; each component reads its own.
#include <string>
#include <vector>

#include "nadine/common/config.h"

namespace nadine {

// Top-level sections a robot config may have. Anything else is a typo and is rejected.
const std::vector<std::string>& known_config_sections();

struct RobotConfig {
  std::string name = "Nadine";       // the robot's name, as it speaks of itself
  int domain = 0;                    // DDS domain id (NADINE_DOMAIN overrides)
  std::string data_dir = "var";      // where memory, galleries and recordings live; relative to the config's repo
  std::string log_level = "info";
};

// The config file to use: `explicit_path` if given, else NADINE_CONFIG, else <source>/configs/default.yaml.
std::string resolve_config_path(const std::string& explicit_path);
// Loads the file (with NADINE__ env overrides) and rejects unknown top-level sections.
ConfigNode load_robot_config(const std::string& path);
RobotConfig read_robot_config(ConfigNode robot_section);
// data_dir made absolute against the repository root (the config's parent of configs/) and created.
std::string resolve_data_dir(const RobotConfig& robot, const std::string& config_path);

}  // namespace nadine
