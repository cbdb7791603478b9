#include "nadine/dds/environment.h"

#include <cstdlib>
#include <string>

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
  if (const char* env = std::getenv("NADINE_DOMAIN")) {
    try {
      const int id = std::stoi(env);
      if (id >= 0 && id <= 232) return id;
    } catch (const std::exception&) {
    }
    log::warn("NADINE_DOMAIN='{}' is not a domain id in [0, 232]; using {}", env, configured);
  }
  return configured;
}

}  // namespace nadine::dds
