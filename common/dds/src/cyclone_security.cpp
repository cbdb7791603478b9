#include "nadine/dds/cyclone_security.h"

#include <string>

#ifndef NADINE_CYCLONE_SECURITY_DIR
#error "NADINE_CYCLONE_SECURITY_DIR must name the folder with libdds_security_auth.so"
#endif

namespace nadine::dds {

dds_qos_t* cyclone_security_qos(const security::IdentityFiles& id) {
  dds_qos_t* qos = dds_create_qos();
  // Debian keeps the plugins out of the linker's path (libddsc0debian/), so they are named in full.
  const std::string dir = NADINE_CYCLONE_SECURITY_DIR;
  dds_qset_prop(qos, "dds.sec.auth.library.path", (dir + "/libdds_security_auth.so").c_str());
  dds_qset_prop(qos, "dds.sec.auth.library.init", "init_authentication");
  dds_qset_prop(qos, "dds.sec.auth.library.finalize", "finalize_authentication");
  dds_qset_prop(qos, "dds.sec.crypto.library.path", (dir + "/libdds_security_crypto.so").c_str());
  dds_qset_prop(qos, "dds.sec.crypto.library.init", "init_crypto");
  dds_qset_prop(qos, "dds.sec.crypto.library.finalize", "finalize_crypto");
  dds_qset_prop(qos, "dds.sec.access.library.path", (dir + "/libdds_security_ac.so").c_str());
  dds_qset_prop(qos, "dds.sec.access.library.init", "init_access_control");
  dds_qset_prop(qos, "dds.sec.access.library.finalize", "finalize_access_control");
  dds_qset_prop(qos, "dds.sec.auth.identity_ca", security::file_uri(id.identity_ca).c_str());
  dds_qset_prop(qos, "dds.sec.auth.identity_certificate", security::file_uri(id.certificate).c_str());
  dds_qset_prop(qos, "dds.sec.auth.private_key", security::file_uri(id.private_key).c_str());
  dds_qset_prop(qos, "dds.sec.access.permissions_ca", security::file_uri(id.permissions_ca).c_str());
  dds_qset_prop(qos, "dds.sec.access.governance", security::file_uri(id.governance).c_str());
  dds_qset_prop(qos, "dds.sec.access.permissions", security::file_uri(id.permissions).c_str());
  return qos;
}

}  // namespace nadine::dds
