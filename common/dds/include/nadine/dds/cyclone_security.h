#pragma once
// DDS Security on Cyclone DDS: Cyclone's own plugins (libdds_security_auth/ac/crypto from
// libddsc0debian) with a keystore identity's files as participant QoS properties. One place for the
// wrapper's Cyclone backend and the Cyclone spy, which must not link the Fast DDS types.
#include <dds/dds.h>

#include "nadine/security/keystore.h"

namespace nadine::dds {

// A participant QoS with the security properties of `identity` (dds_delete_qos it).
dds_qos_t* cyclone_security_qos(const security::IdentityFiles& identity);

}  // namespace nadine::dds
