#include "nadine/dds/test_participants.h"

#define CATCH_CONFIG_EXTERNAL_INTERFACES
#include <catch2/catch.hpp>

#include <cstdlib>
#include <map>
#include <mutex>

namespace nadine::dds::testing {
namespace {
std::mutex g_mutex;
std::map<std::string, std::shared_ptr<Participant>>& pool() {
  static auto* p = new std::map<std::string, std::shared_ptr<Participant>>();  // never destroyed statically
  return *p;
}
}  // namespace

int test_domain() {
  const char* env = std::getenv("NADINE_DOMAIN");
  return env ? std::atoi(env) : 17;
}

std::shared_ptr<Participant> participant(const std::string& slot) { return participant(slot, process_vendor()); }

std::shared_ptr<Participant> participant(const std::string& slot, Vendor vendor) {
  std::lock_guard lock(g_mutex);
  auto& p = pool()[slot + "@" + std::string(vendor_name(vendor))];
  if (!p) {
    auto created = Participant::create(test_domain(), "test-" + slot, security::active_identity("test-" + slot, true), vendor);
    if (!created) FAIL("cannot create participant: " << created.error().message);
    p = created.value();
  }
  return p;
}

void release_participants() {
  std::lock_guard lock(g_mutex);
  pool().clear();
}

struct ReleaseAtEnd : Catch::TestEventListenerBase {
  using TestEventListenerBase::TestEventListenerBase;
  void testRunEnded(const Catch::TestRunStats&) override { release_participants(); }
};
CATCH_REGISTER_LISTENER(ReleaseAtEnd)

}  // namespace nadine::dds::testing
