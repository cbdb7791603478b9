#include "nadine/dds/environment.h"

#include <cstdlib>
#include <string>

#include "nadine/common/config.h"
#include "nadine/common/log.h"

#ifndef NADINE_DDS_CONFIG_DIR
#error "NADINE_DDS_CONFIG_DIR must name the folder with the loopback profiles"
#endif

namespace nadine::dds {

void use_loopback_profiles_by_default() {
  // 0: keep what the caller exported; that is how a deployment profile is chosen.
  const char* dir = std::getenv("NADINE_DDS_CONFIG_DIR");
  const std::string base = dir ? dir : NADINE_DDS_CONFIG_DIR;
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", (base + "/fastdds_loopback.xml").c_str(), 0);
  setenv("CYCLONEDDS_URI", ("file://" + base + "/cyclonedds_loopback.xml").c_str(), 0);
}

int resolve_domain_id(int configured) {
  if (const char* env = std::getenv("NADINE_DOMAIN"); env && *env) {
    // The whole value must be a number in range: "abc", "-1", "300" and "7x" are mistakes, and a
    // mistake that silently meant domain 0 would join the wrong robot.
    const std::string text = env;
    const bool digits = text.size() <= 3 && text.find_first_not_of("0123456789") == std::string::npos;
    const int id = digits ? std::stoi(text) : -1;
    if (id < 0 || id > 232) throw ConfigError("NADINE_DOMAIN='" + text + "' is not a domain id in [0, 232]");
    return id;
  }
  return configured;
}

}  // namespace nadine::dds
