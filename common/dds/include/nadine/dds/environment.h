#pragma once
// Vendor-neutral DDS set-up every binary shares (Fast DDS services and the Cyclone spy alike).
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "nadine/common/config.h"

namespace nadine::dds {

// Sets FASTRTPS_DEFAULT_PROFILES_FILE and CYCLONEDDS_URI to the project's loopback-only profiles
// (configs/dds/, or $NADINE_DDS_CONFIG_DIR) unless the caller already exported them: that is how a
// deployment profile is opted into. Every main() calls this before any DDS call.
void use_loopback_profiles_by_default();

// The domain id: NADINE_DOMAIN if set, else `configured` (the robot config's robot.domain). A
// NADINE_DOMAIN that is not an integer in [0, 232] throws ConfigError (exit 2 in every program).
int resolve_domain_id(int configured);

// The DDS implementation under nadine::dds. Both carry the same XCDR1 bytes, so a mesh may mix them.
enum class Vendor { kFastDds, kCycloneDds };

inline constexpr Vendor kDefaultVendor = Vendor::kFastDds;

// "fastdds" / "cyclonedds", as NADINE_DDS_VENDOR and dds.vendor spell them.
std::string_view vendor_name(Vendor vendor);
// nullopt for anything else.
std::optional<Vendor> parse_vendor(std::string_view text);

// The process's vendor: NADINE_DDS_VENDOR if set, else what configure_vendor() recorded (the robot
// config's dds.vendor), else kDefaultVendor. A NADINE_DDS_VENDOR that names no vendor throws
// ConfigError naming the variable: a typo must not silently run the other middleware.
Vendor process_vendor();
// Records dds.vendor from the robot config ("" keeps the default); run_service calls it.
// Throws ConfigError naming `key` for an unknown vendor.
void configure_vendor(const std::string& value, const std::string& key = "dds.vendor");

// The robot config's `dds:` section, read whole (an unknown key is a ConfigError naming it), by
// run_service and by the whole-file check alike: the keystore, dds.vendor and dds.vendors
// ({service: vendor}, a mixed mesh from one config; every entry checked).
struct DdsSection {
  std::string keystore;
  std::string vendor{"fastdds"};
  std::map<std::string, std::string> vendors;
};
DdsSection read_dds_section(ConfigNode node);

}  // namespace nadine::dds
