// DDS Security on the Cyclone DDS backend of nadine::dds, with the keystore files Fast DDS uses
// (tools/security). The real affect-engine runs as a child on Cyclone (NADINE_DDS_VENDOR) secured
// by NADINE_KEYSTORE; in this process a secured Cyclone probe and a secured Fast DDS probe talk to
// it and to each other; a plain Fast DDS participant hears none of them; an identity not granted a
// writer is refused it; an expired identity is a ConfigError, never a plaintext participant.
//
// Cyclone 0.10 holds one security configuration per domain and process: a second participant of
// another identity (or a plain one) in the same process is refused or runs under the first one's
// permissions. Services have one participant each, so the second Cyclone identity is a child here.
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "nadine/common/config.h"
#include "nadine/dds/endpoint.h"
#include "nadine/dds/test_participants.h"
#include "nadine/dds/topics.h"
#include "nadine/security/keystore.h"
#include "nadine/security_tool/keystore_builder.h"
#include "nadine_child.h"

namespace fs = std::filesystem;
namespace ndds = nadine::dds;
namespace st = nadine::security_tool;
using nadine::system_test::Child;
using namespace std::chrono_literals;

namespace {

// The window in which a refused outsider is given every chance to be heard: secured peers here
// match within a few seconds.
constexpr auto kOutsiderWindow = 4s;

nadine::security::IdentityFiles identity(const fs::path& keystore, const std::string& name) {
  return nadine::security::identity_files(keystore, name, true, "test");
}

std::shared_ptr<ndds::Participant> secured(const fs::path& keystore, const std::string& name, ndds::Vendor vendor) {
  auto p = ndds::Participant::create(ndds::testing::test_domain(), name, identity(keystore, name), vendor);
  REQUIRE(p.ok());
  REQUIRE(p.value()->identity() == name);
  REQUIRE(p.value()->vendor() == vendor);
  return p.value();
}

st::Grants grants_of(const std::string& identity) {
  const ndds::TopicGrants g = ndds::grants_of(identity);
  return st::Grants{{g.publish.begin(), g.publish.end()}, {g.subscribe.begin(), g.subscribe.end()}};
}

}  // namespace

TEST_CASE("DDS Security on the Cyclone backend: the keystore's identities talk, outsiders hear nothing") {
  const fs::path root = fs::temp_directory_path() / ("nadine_security_cyclone_" + std::to_string(::getpid()));
  fs::remove_all(root);
  const fs::path robot = root / "robot";
  st::IssueOptions options;
  options.days = 2;
  REQUIRE(st::init_keystore(robot, options));
  // Identities that run on Cyclone get the common name that makes Cyclone start the handshake with
  // Fast DDS peers (tools/security/README.md, "Cyclone identities"): affect-engine is re-issued so.
  st::IssueOptions on_cyclone = options;
  on_cyclone.cyclone = true;
  REQUIRE(st::add_identity(robot, "affect-engine", grants_of("affect-engine"), on_cyclone));
  REQUIRE(st::add_identity(robot, "cyclone-probe",
                           st::Grants{{"perception/utterance"}, {"system/heartbeat", "dialogue/agent_status"}}, on_cyclone));
  REQUIRE(st::add_identity(robot, "fast-probe",
                           st::Grants{{"dialogue/agent_status"}, {"system/heartbeat", "perception/utterance"}}, options));
  st::IssueOptions expired = on_cyclone;
  expired.days = 1;
  expired.not_before = std::chrono::system_clock::now() - std::chrono::hours(24 * 30);
  REQUIRE(st::add_identity(robot, "stale", st::Grants{{"perception/utterance"}, {}}, expired));

  // The real service, on Cyclone, secured by the environment alone.
  setenv("NADINE_KEYSTORE", robot.c_str(), 1);
  setenv("NADINE_DDS_VENDOR", "cyclonedds", 1);
  Child engine({nadine::system_test::bin_dir() + "/affect-engine", "--domain", std::to_string(ndds::testing::test_domain())},
               root / "affect-engine.log");
  unsetenv("NADINE_DDS_VENDOR");
  unsetenv("NADINE_KEYSTORE");
  INFO("affect-engine log:\n" << engine.output());

  auto cyclone_probe = secured(robot, "cyclone-probe", ndds::Vendor::kCycloneDds);
  auto fast_probe = secured(robot, "fast-probe", ndds::Vendor::kFastDds);
  auto beats_on_cyclone = ndds::Subscriber<nadine::Heartbeat>::create(cyclone_probe, ndds::topics::kHeartbeat).value();
  auto beats_on_fast = ndds::Subscriber<nadine::Heartbeat>::create(fast_probe, ndds::topics::kHeartbeat).value();
  auto is_engine = [](const nadine::Heartbeat& h) { return h.service() == "affect-engine"; };

  // Cyclone to Cyclone across processes, and Cyclone to Fast DDS, secured.
  REQUIRE(beats_on_cyclone->wait_for(is_engine, 60s).has_value());
  REQUIRE(beats_on_fast->wait_for(is_engine, 60s).has_value());
  CHECK(engine.output().find("DDS Security on (Cyclone DDS): identity 'affect-engine'") != std::string::npos);

  // In this process: Cyclone to Fast DDS and Fast DDS to Cyclone, secured.
  auto utterances_out = ndds::Publisher<nadine::Utterance>::create(cyclone_probe, ndds::topics::kUtterance).value();
  auto utterances_in = ndds::Subscriber<nadine::Utterance>::create(fast_probe, ndds::topics::kUtterance).value();
  auto status_out = ndds::Publisher<nadine::AgentStatus>::create(fast_probe, ndds::topics::kAgentStatus).value();
  auto status_in = ndds::Subscriber<nadine::AgentStatus>::create(cyclone_probe, ndds::topics::kAgentStatus).value();
  REQUIRE(utterances_out->wait_for_matched(1, 30s));
  REQUIRE(status_out->wait_for_matched(1, 30s));
  nadine::Utterance secret;
  secret.text("secret");
  REQUIRE(utterances_out->write(secret));
  nadine::AgentStatus thinking;
  thinking.state("thinking");
  REQUIRE(status_out->write(thinking));
  auto got_secret = utterances_in->wait_next(10s);
  REQUIRE(got_secret.has_value());
  CHECK(got_secret->text() == "secret");
  auto got_status = status_in->wait_next(10s);
  REQUIRE(got_status.has_value());
  CHECK(got_status->state() == "thinking");

  // A plain participant hears nothing: not the service's heartbeat, not the probe's utterances.
  {
    auto plain = ndds::Participant::create(ndds::testing::test_domain(), "outsider", std::nullopt, ndds::Vendor::kFastDds).value();
    REQUIRE(plain->identity().empty());
    auto snoop_beats = ndds::Subscriber<nadine::Heartbeat>::create(plain, ndds::topics::kHeartbeat).value();
    auto snoop_words = ndds::Subscriber<nadine::Utterance>::create(plain, ndds::topics::kUtterance).value();
    const auto end = std::chrono::steady_clock::now() + kOutsiderWindow;
    while (std::chrono::steady_clock::now() < end) {
      REQUIRE(utterances_out->write(secret));
      CHECK_FALSE(snoop_words->wait_next(200ms).has_value());
    }
    CHECK_FALSE(snoop_beats->wait_next(10ms).has_value());
    CHECK(snoop_beats->matched() == 0);
    CHECK(snoop_words->matched() == 0);
  }

  // The permissions hold on the Cyclone side: cyclone-probe may not write agent_status.
  CHECK_FALSE(ndds::Publisher<nadine::AgentStatus>::create(cyclone_probe, ndds::topics::kAgentStatus).ok());

  // Asked-for security that cannot be applied is a ConfigError, never plaintext.
  CHECK_THROWS_AS(ndds::Participant::create(ndds::testing::test_domain(), "stale", identity(robot, "stale"),
                                            ndds::Vendor::kCycloneDds),
                  nadine::ConfigError);

  CHECK(engine.stop() == 0);
  fs::remove_all(root);
}
