#pragma once
// DDS tests share a few participants per process, as services have one each: Fast DDS hands out
// participant ids (and their discovery ports) from a small range, so tests must not create
// dozens. They are destroyed when the Catch2 run ends, before Fast DDS's own singletons go.
#include <memory>
#include <string>

#include "nadine/dds/participant.h"

namespace nadine::dds::testing {

// The domain of this test binary: NADINE_DOMAIN (set per binary by nadine_dds_test), else 17.
int test_domain();
// The participant named `slot` ("a", "b", ...), created on first use, on the process's vendor.
std::shared_ptr<Participant> participant(const std::string& slot);
// The same on an explicit vendor (vendor interoperability tests hold one of each).
std::shared_ptr<Participant> participant(const std::string& slot, Vendor vendor);
// Destroys all of them (called automatically at the end of the Catch2 run).
void release_participants();

}  // namespace nadine::dds::testing
