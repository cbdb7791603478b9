#pragma once
// Vendor-neutral DDS set-up every binary shares (Fast DDS services and the Cyclone spy alike).

namespace nadine::dds {

// Sets FASTRTPS_DEFAULT_PROFILES_FILE and CYCLONEDDS_URI to the project's loopback-only profiles
// (configs/dds/, or $NADINE_DDS_CONFIG_DIR) unless the caller already exported them: that is how a
// deployment profile is opted into. Every main() calls this before any DDS call.
void use_loopback_profiles_by_default();

// The domain id: NADINE_DOMAIN if set, else `configured` (the robot config's robot.domain). A
// NADINE_DOMAIN that is not an integer in [0, 232] throws ConfigError (exit 2 in every program).
int resolve_domain_id(int configured);

}  // namespace nadine::dds
