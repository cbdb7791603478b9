#include "nadine/cli/config_check.h"

#include <functional>

#include "nadine/actuator/bridge_config.h"
#include "nadine/affect/affect_config.h"
#include "nadine/agent/agent_config.h"
#include "nadine/animation/animation_config.h"
#include "nadine/animation/rig.h"
#include "nadine/asr/asr_config.h"
#include "nadine/cli/launch_plan.h"
#include "nadine/common/robot_config.h"
#include "nadine/dds/environment.h"
#include "nadine/dashboard/dashboard_state.h"
#include "nadine/llm/llm_config.h"
#include "nadine/memory/memory_config.h"
#include "nadine/sensor_gateway/sensor_gateway_config.h"
#include "nadine/tool_hub/tools_config.h"
#include "nadine/vision/vision_config.h"

namespace nadine::cli {

namespace {

struct SectionReader {
  const char* section;
  std::function<void(ConfigNode)> read;
};

// One reader per section of known_config_sections(); the same functions the services call.
const std::vector<SectionReader>& readers() {
  static const std::vector<SectionReader> all = {
      {"robot", [](ConfigNode n) { read_robot_config(n); }},
      {"services", [](ConfigNode n) { read_launch_plan(n); }},
      {"dds", [](ConfigNode n) { dds::read_dds_section(n); }},
      {"sensors", [](ConfigNode n) { sensor_gateway::read_sensor_gateway_config(n); }},
      {"vision", [](ConfigNode n) { vision::read_vision_config(n); }},
      {"asr", [](ConfigNode n) { asr::read_asr_config(n); }},
      {"agent", [](ConfigNode n) { agent::read_agent_config(n); }},
      {"memory", [](ConfigNode n) { memory::read_memory_config(n); }},
      {"llm", [](ConfigNode n) { llm::read_llm_config(n); }},
      {"tools", [](ConfigNode n) { tool_hub::read_tools_config(n); }},
      {"affect", [](ConfigNode n) { affect::read_affect_config(n); }},
      {"animation", [](ConfigNode n) { animation::read_animation_config(n); }},
      {"actuators", [](ConfigNode n) { actuator::read_bridge_config(n); }},
      {"dashboard",
       [](ConfigNode n) {
         const dashboard::DashboardConfig config = dashboard::read_dashboard_config(n);
         if (!dashboard::parse_listen_address(config.listen)) n.fail("listen", "'" + config.listen + "' is not HOST:PORT");
       }},
      // An inline rig (a rig file's own section) is read as the animation engine reads one.
      {"rig", [](ConfigNode n) { animation::read_rig(n); }},
  };
  return all;
}

}  // namespace

ConfigCheckResult check_robot_config(const std::string& config_path) {
  ConfigCheckResult result;
  ConfigNode root;
  try {
    root = load_robot_config(config_path);  // unknown top-level sections are errors here
  } catch (const ConfigError& e) {
    result.errors.push_back(e.what());
    return result;
  }
  for (const SectionReader& reader : readers()) {
    // Absent optional sections keep their defaults; `rig` is only read when written down.
    if (std::string(reader.section) == "rig" && !root.has("rig")) continue;
    try {
      reader.read(root.child(reader.section));
      result.checked.push_back(reader.section);
    } catch (const ConfigError& e) {
      result.errors.push_back(e.what());
    } catch (const std::exception& e) {
      result.errors.push_back(config_path + ": " + reader.section + ": " + e.what());
    }
  }
  return result;
}

}  // namespace nadine::cli
