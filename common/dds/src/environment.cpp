#include "nadine/dds/environment.h"

#include <atomic>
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

std::string_view vendor_name(Vendor vendor) { return vendor == Vendor::kCycloneDds ? "cyclonedds" : "fastdds"; }

std::optional<Vendor> parse_vendor(std::string_view text) {
  if (text == "fastdds") return Vendor::kFastDds;
  if (text == "cyclonedds") return Vendor::kCycloneDds;
  return std::nullopt;
}

namespace {
// -1: not configured; else the Vendor's value.
std::atomic<int> g_configured_vendor{-1};
}  // namespace

Vendor process_vendor() {
  if (const char* env = std::getenv("NADINE_DDS_VENDOR"); env != nullptr && *env != '\0') {
    const auto vendor = parse_vendor(env);
    if (!vendor) {
      throw ConfigError(std::string("NADINE_DDS_VENDOR=") + env + ": not a DDS vendor (fastdds or cyclonedds)");
    }
    return *vendor;
  }
  const int configured = g_configured_vendor.load();
  return configured < 0 ? kDefaultVendor : static_cast<Vendor>(configured);
}

void configure_vendor(const std::string& value, const std::string& key) {
  if (value.empty()) return;
  const auto vendor = parse_vendor(value);
  if (!vendor) throw ConfigError(key + ": '" + value + "' is not a DDS vendor (fastdds or cyclonedds)");
  g_configured_vendor.store(static_cast<int>(*vendor));
}

DdsSection read_dds_section(ConfigNode node) {
  DdsSection section;
  node.get("keystore", section.keystore);
  node.get_choice("vendor", section.vendor, {"fastdds", "cyclonedds"});
  ConfigNode per_service = node.child("vendors");
  for (const std::string& name : per_service.keys()) {
    std::string vendor;
    per_service.get_choice(name, vendor, {"fastdds", "cyclonedds"});
    section.vendors[name] = vendor;
  }
  per_service.finish();
  node.finish();
  return section;
}

}  // namespace nadine::dds
