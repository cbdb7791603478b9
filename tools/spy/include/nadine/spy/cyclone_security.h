#pragma once
// DDS Security for the Cyclone spy: its identity; the QoS is nadine::dds::cyclone_security_qos
// (nadine/dds/cyclone_security.h), shared with the wrapper's Cyclone backend.
#include <optional>

#include "nadine/security/keystore.h"

namespace nadine::spy {

// The spy's identity when a keystore is in force: NADINE_IDENTITY, else the read-only "nadine-spy".
// Throws ConfigError naming the key when the files are missing.
std::optional<security::IdentityFiles> spy_identity();

}  // namespace nadine::spy
