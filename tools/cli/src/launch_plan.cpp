#include "nadine/cli/launch_plan.h"

namespace nadine::cli {

LaunchPlan read_launch_plan(ConfigNode section) {
  LaunchPlan plan;
  section.get("grace_ms", plan.grace_ms, 100, 60000);
  plan.knowledge_set = section.has("knowledge");
  section.get("knowledge", plan.knowledge);
  for (ConfigNode item : section.items("launch")) {
    LaunchItem entry;
    if (item.yaml().IsScalar()) {
      entry.name = item.yaml().as<std::string>();
    } else {
      item.require("name", entry.name);
      item.get("args", entry.args);
      item.get("restart", entry.restart);
      item.finish();
    }
    if (entry.name.empty() || entry.name.find('/') != std::string::npos)
      section.fail("launch", "'" + entry.name + "' is not a program name in build/bin");
    plan.launch.push_back(std::move(entry));
  }
  section.finish();
  return plan;
}

}  // namespace nadine::cli
