#include "nadine/spy/cyclone_security.h"

#include <string>

#include "nadine/dds/topics.h"

namespace nadine::spy {

std::optional<security::IdentityFiles> spy_identity() {
  return security::active_identity(std::string(dds::kReadsEverything), /*for_dds=*/true);
}

}  // namespace nadine::spy
