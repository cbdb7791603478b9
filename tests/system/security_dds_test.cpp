// DDS Security end to end, in this test's network namespace: the real actuator-bridge and
// actuator-sim executables run secured by NADINE_KEYSTORE (their own identities), the robot's
// animation-engine identity drives them, and then four outsiders try:
//   - an intruder without a certificate (a Fast DDS participant and the real `nadine-spy list`):
//     it discovers no secured topic, receives no sample, and its frames move nothing;
//   - an identity of the robot's CA whose permissions do not grant control/animation_frame:
//     Fast DDS refuses it the writer;
//   - the same identity with a forged permissions document (signed by a permissions CA of its
//     own that grants the topic): its writer exists, but the bridge never matches it, and neither
//     the bridge's commands nor the simulator's measured joints ever take its values;
//   - a participant of another keystore (another identity CA): same as the forger;
//   - an expired certificate of the robot's CA: the participant cannot be created at all.
// The spy with its read-only identity sees the secured topics it is granted (its permissions grant
// no writer: tools/security's keystore_test checks the document).
// "No motion" is judged on both control/actuator_state (what the bridge commands) and
// sim/actuator_state (what the simulated servos measured).
#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "nadine/common/clock.h"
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
using nadine::security::IdentityFiles;
using nadine::system_test::Child;
using namespace std::chrono_literals;

namespace {

std::string read(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The bounded window in which an outsider is given every chance to be heard. Secured peers of
// this test match within about a second; a refused one never does.
constexpr auto kOutsiderWindow = 4s;

IdentityFiles identity(const fs::path& keystore, const std::string& name) {
  return nadine::security::identity_files(keystore, name, true, "test");
}

// Frames at 50 Hz from a thread while alive.
class FrameSource {
 public:
  FrameSource(ndds::Publisher<nadine::AnimationFrame>& pub, float head_yaw) : pub_(pub) {
    thread_ = std::thread([this, head_yaw] {
      std::uint32_t seq = 0;
      while (running_) {
        nadine::AnimationFrame f;
        f.seq(++seq);
        f.stamp(nadine::wall_clock_now());
        nadine::Channel c;
        c.name("head_yaw");
        c.value(head_yaw);
        f.channels().push_back(c);
        pub_.write(f);
        ++sent_;
        std::this_thread::sleep_for(20ms);  // the frame rate, not a synchronisation
      }
    });
  }
  ~FrameSource() {
    running_ = false;
    thread_.join();
  }
  int sent() const { return sent_; }

 private:
  ndds::Publisher<nadine::AnimationFrame>& pub_;
  std::atomic<bool> running_{true};
  std::atomic<int> sent_{0};
  std::thread thread_;
};

// Every head_yaw the bridge commanded and the simulator measured, from the test's secured observer.
class Joints {
 public:
  void on_bridge(const nadine::ActuatorState& s) { record(s, commanded_, true); }
  void on_sim(const nadine::ActuatorState& s) { record(s, measured_, false); }
  // Whether any value within 0.02 of `v` was seen since reset().
  bool commanded_near(float v) { return near(commanded_, v); }
  bool measured_near(float v) { return near(measured_, v); }
  std::size_t bridge_samples() {
    std::lock_guard lock(mutex_);
    return commanded_.size();
  }
  void reset() {
    std::lock_guard lock(mutex_);
    commanded_.clear();
    measured_.clear();
  }

 private:
  void record(const nadine::ActuatorState& s, std::vector<float>& into, bool commanded) {
    for (const auto& j : s.joints()) {
      if (j.name().to_string() != "head_yaw") continue;
      std::lock_guard lock(mutex_);
      into.push_back(commanded ? j.commanded() : j.measured());
    }
  }
  bool near(const std::vector<float>& values, float v) {
    std::lock_guard lock(mutex_);
    return std::any_of(values.begin(), values.end(), [&](float x) { return std::abs(x - v) < 0.02f; });
  }
  std::mutex mutex_;
  std::vector<float> commanded_, measured_;
};

// Topics a participant's discovery reported (for the intruder).
class DiscoveryLog : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    std::lock_guard lock(mutex_);
    topics_.insert(info.info.topicName().to_string());
  }
  void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    std::lock_guard lock(mutex_);
    topics_.insert(info.info.topicName().to_string());
  }
  std::set<std::string> topics() {
    std::lock_guard lock(mutex_);
    return topics_;
  }

 private:
  std::mutex mutex_;
  std::set<std::string> topics_;
};

// The writers/readers columns of `nadine-spy list` for a topic: "W R".
std::string spy_counts(const std::string& listing, const std::string& topic) {
  std::istringstream in(listing);
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string name, type, writers, readers;
    words >> name >> type >> writers >> readers;
    if (name == topic) return writers + " " + readers;
  }
  return "absent";
}

}  // namespace

TEST_CASE("DDS Security: only the robot's identities, within their permissions, are heard") {
  // Fast DDS's security plugins, whatever vendor the run chose (the test reads Fast DDS entities
  // through raw()); Cyclone's are system_security_cyclone_test's.
  unsetenv("NADINE_DDS_VENDOR");
  const fs::path root = fs::temp_directory_path() / ("nadine_security_dds_" + std::to_string(::getpid()));
  fs::remove_all(root);
  const fs::path robot = root / "robot", foreign = root / "foreign", forgery = root / "forgery";
  // One keystore for the whole binary (each costs about a second), plus the outsiders'.
  st::IssueOptions options;
  options.days = 2;
  REQUIRE(st::init_keystore(robot, options));
  REQUIRE(st::init_keystore(foreign, options));
  REQUIRE(st::init_keystore(forgery, options));
  REQUIRE(st::add_identity(
      robot, "test-observer",
      st::Grants{{}, {"control/actuator_state", "sim/actuator_state", "system/heartbeat"}}, options));
  REQUIRE(st::add_identity(robot, "forger", st::Grants{{}, {"system/heartbeat"}}, options));
  REQUIRE(st::add_identity(forgery, "forger", st::Grants{{"control/animation_frame"}, {}}, options));
  st::IssueOptions expired = options;
  expired.days = 1;
  expired.not_before = std::chrono::system_clock::now() - std::chrono::hours(24 * 30);
  REQUIRE(st::add_identity(robot, "stale", st::Grants{{"control/animation_frame"}, {}}, expired));

  // The rig of the Nadine robot with its serial ports in this test's folder.
  std::string rig = read(std::string(NADINE_SOURCE_DIR) + "/configs/robots/nadine_joints.yaml");
  for (std::size_t at = rig.find("/tmp/nadine-sim/"); at != std::string::npos;
       at = rig.find("/tmp/nadine-sim/")) {
    rig.replace(at, std::string("/tmp/nadine-sim/").size(), root.string() + "/");
  }
  const std::string rig_path = (root / "rig.yaml").string();
  std::ofstream(rig_path) << rig;
  const std::string config_path = (root / "robot.yaml").string();
  std::ofstream(config_path) << "actuators:\n  rig_file: " << rig_path << "\n  safe_after_ms: 200\n";
  const std::string domain = std::to_string(ndds::testing::test_domain());
  const int domain_id = ndds::testing::test_domain();

  // The observer first, so it sees every state from the start.
  auto observer =
      ndds::Participant::create(domain_id, "test-observer", identity(robot, "test-observer")).value();
  REQUIRE(observer->identity() == "test-observer");
  Joints joints;
  auto bridge_states = ndds::Subscriber<nadine::ActuatorState>::create(
                           observer, ndds::topics::kActuatorState,
                           [&](const nadine::ActuatorState& s) { joints.on_bridge(s); })
                           .value();
  auto sim_states = ndds::Subscriber<nadine::ActuatorState>::create(
                        observer, ndds::topics::kSimActuatorState,
                        [&](const nadine::ActuatorState& s) { joints.on_sim(s); })
                        .value();

  // The body, secured: actuator-sim and actuator-bridge inherit NADINE_KEYSTORE.
  setenv("NADINE_KEYSTORE", robot.c_str(), 1);
  const std::string ports = (root / "ports").string();
  Child sim({nadine::system_test::bin_dir() + "/actuator-sim", "--rig", rig_path, "--paths-file", ports,
             "--domain", domain, "--publish-hz", "25"},
            root / "actuator-sim.log");
  for (int i = 0; i < 2000 && !fs::exists(ports); ++i) std::this_thread::sleep_for(10ms);
  REQUIRE(fs::exists(ports));
  Child bridge({nadine::system_test::bin_dir() + "/actuator-bridge", "--config", config_path, "--domain",
                domain, "--log-level", "info"},
               root / "actuator-bridge.log");
  unsetenv("NADINE_KEYSTORE");
  INFO("bridge log:\n"
       << read(root / "actuator-bridge.log") << "\nsim log:\n"
       << read(root / "actuator-sim.log"));
  REQUIRE(bridge_states->wait_for_matched(1, 30s));
  REQUIRE(sim_states->wait_for_matched(1, 30s));

  // 1. The robot's own animation-engine identity moves the head: the secured path works.
  {
    auto engine =
        ndds::Participant::create(domain_id, "animation-engine", identity(robot, "animation-engine")).value();
    auto frames =
        ndds::Publisher<nadine::AnimationFrame>::create(engine, ndds::topics::kAnimationFrame).value();
    REQUIRE(frames->wait_for_matched(1, 30s));
    FrameSource source(*frames, 0.4f);
    bool moved = false;
    for (int i = 0; i < 3000 && !moved; ++i) {
      moved = joints.commanded_near(0.4f) && joints.measured_near(0.4f);
      if (!moved) std::this_thread::sleep_for(10ms);
    }
    REQUIRE(moved);
  }
  // The watchdog brings the head back to rest once the frames stop.
  for (int i = 0; i < 3000; ++i) {
    joints.reset();
    std::this_thread::sleep_for(50ms);
    if (joints.commanded_near(0.0f) && !joints.commanded_near(0.4f)) break;
  }

  // 2. An intruder without a certificate: a plain Fast DDS participant and the real spy.
  {
    DiscoveryLog discovered;
    auto intruder = ndds::Participant::create(domain_id, "intruder", std::nullopt).value();
    REQUIRE(intruder->identity().empty());
    intruder->raw()->set_listener(&discovered);
    auto snoop =
        ndds::Subscriber<nadine::ActuatorState>::create(intruder, ndds::topics::kActuatorState).value();
    auto frames =
        ndds::Publisher<nadine::AnimationFrame>::create(intruder, ndds::topics::kAnimationFrame).value();
    joints.reset();
    {
      FrameSource source(*frames, 0.9f);
      // The real spy without a keystore lists the domain meanwhile, until it has found the
      // intruder's own endpoints (so the listing is complete; a condition, not a time).
      std::string listing;
      for (int attempt = 0; attempt < 10 && spy_counts(listing, "control/animation_frame") != "1 0";
           ++attempt) {
        Child spy(
            {nadine::system_test::bin_dir() + "/nadine-spy", "list", "--domain", domain, "--wait-ms", "3000", "--no-rates"},
            root / "intruder-spy.log");
        REQUIRE(spy.wait() == 0);
        listing = read(root / "intruder-spy.log");
      }
      INFO(listing);
      // It sees the intruder's own unsecured writer (so the listing works) and none of the robot's.
      CHECK(spy_counts(listing, "control/animation_frame") == "1 0");
      CHECK(spy_counts(listing, "control/actuator_state") == "0 1");  // the intruder's own reader only
      CHECK(spy_counts(listing, "sim/actuator_state") == "0 0");
      CHECK(spy_counts(listing, "system/heartbeat") == "0 0");
      CHECK_FALSE(snoop->wait_for_matched(1, kOutsiderWindow));
      CHECK(source.sent() > 100);
    }
    CHECK_FALSE(snoop->wait_next(100ms).has_value());
    CHECK(frames->matched() == 0);
    const auto topics = discovered.topics();
    for (const auto& t : topics) INFO("intruder discovered " << t);
    // What it discovered is its own spy's unsecured endpoints at most, never a secured one.
    CHECK(topics.count("sim/actuator_state") == 0);
    CHECK(topics.count("system/heartbeat") == 0);
    CHECK(joints.bridge_samples() > 0);  // the robot kept talking meanwhile
    CHECK_FALSE(joints.commanded_near(0.9f));
    CHECK_FALSE(joints.measured_near(0.9f));
  }

  // 3. A robot identity without permission on control/animation_frame is refused the writer.
  {
    auto forger = ndds::Participant::create(domain_id, "forger", identity(robot, "forger")).value();
    auto frames = ndds::Publisher<nadine::AnimationFrame>::create(forger, ndds::topics::kAnimationFrame);
    CHECK_FALSE(frames);
    if (!frames) INFO(frames.error().message);
    // Its granted topic works, so it is not refused wholesale.
    CHECK(ndds::Subscriber<nadine::Heartbeat>::create(forger, ndds::topics::kHeartbeat));
  }

  // 4. The same certificate with a forged permissions document that grants the topic.
  {
    IdentityFiles forged = identity(robot, "forger");
    forged.permissions_ca = nadine::security::layout::permissions_ca_cert(forgery);
    forged.governance = nadine::security::layout::governance_p7s(forgery);
    forged.permissions = nadine::security::layout::permissions_p7s(forgery, "forger");
    auto forger = ndds::Participant::create(domain_id, "forger", forged).value();
    auto frames = ndds::Publisher<nadine::AnimationFrame>::create(forger, ndds::topics::kAnimationFrame);
    REQUIRE(frames);  // its own plugin believes the forgery; the bridge's does not
    joints.reset();
    {
      FrameSource source(**frames, 0.8f);
      CHECK_FALSE((*frames)->wait_for_matched(1, kOutsiderWindow));
      CHECK(source.sent() > 100);
    }
    CHECK(joints.bridge_samples() > 0);
    CHECK_FALSE(joints.commanded_near(0.8f));
    CHECK_FALSE(joints.measured_near(0.8f));
  }

  // 5. Another keystore's animation-engine (another identity CA and permissions CA).
  {
    auto outsider =
        ndds::Participant::create(domain_id, "animation-engine", identity(foreign, "animation-engine"))
            .value();
    auto frames =
        ndds::Publisher<nadine::AnimationFrame>::create(outsider, ndds::topics::kAnimationFrame).value();
    joints.reset();
    {
      FrameSource source(*frames, 0.6f);
      CHECK_FALSE(frames->wait_for_matched(1, kOutsiderWindow));
    }
    CHECK(joints.bridge_samples() > 0);
    CHECK_FALSE(joints.commanded_near(0.6f));
    CHECK_FALSE(joints.measured_near(0.6f));
  }

  // 6. An expired certificate of the robot's CA: refused before it can say a word.
  try {
    auto stale = ndds::Participant::create(domain_id, "stale", identity(robot, "stale"));
    FAIL("a participant with an expired certificate was created");
  } catch (const nadine::ConfigError& e) {
    CHECK(std::string(e.what()).find("refused the security files of identity 'stale'") != std::string::npos);
  }

  // 7. The spy with its read-only identity sees the secured topics.
  {
    setenv("NADINE_KEYSTORE", robot.c_str(), 1);
    Child echo({nadine::system_test::bin_dir() + "/nadine-spy", "echo", "sim/actuator_state", "--count", "2",
                "--domain", domain},
               root / "spy-echo.log");
    Child heartbeat({nadine::system_test::bin_dir() + "/nadine-spy", "echo", "system/heartbeat", "--count",
                     "1", "--domain", domain},
                    root / "spy-heartbeat.log");
    // Its handshakes with every secured participant take a while on a loaded machine: list again
    // until the secured writers are there (a condition, not a time).
    std::string listing;
    auto complete = [&] {
      return spy_counts(listing, "sim/actuator_state").rfind("1 ", 0) == 0 &&
             spy_counts(listing, "control/actuator_state").rfind("1 ", 0) == 0 &&
             spy_counts(listing, "system/heartbeat").rfind("1 ", 0) == 0;
    };
    for (int attempt = 0; attempt < 10 && !complete(); ++attempt) {
      Child spy(
          {nadine::system_test::bin_dir() + "/nadine-spy", "list", "--domain", domain, "--wait-ms", "3000", "--no-rates"},
          root / "spy.log");
      REQUIRE(spy.wait() == 0);
      listing = read(root / "spy.log");
    }
    unsetenv("NADINE_KEYSTORE");
    INFO(listing);
    // Writers: the bridge's state and heartbeat, the simulator's state; readers: the bridge's
    // frames (the echo processes started beside the listing add readers of their own).
    CHECK(spy_counts(listing, "control/actuator_state").rfind("1 ", 0) == 0);
    CHECK(spy_counts(listing, "sim/actuator_state").rfind("1 ", 0) == 0);
    CHECK(spy_counts(listing, "system/heartbeat").rfind("1 ", 0) == 0);
    CHECK(spy_counts(listing, "control/animation_frame") == "0 1");
    REQUIRE(echo.wait() == 0);
    REQUIRE(heartbeat.wait() == 0);
    INFO(read(root / "spy-echo.log"));
    CHECK(read(root / "spy-echo.log").find("head_yaw") != std::string::npos);
    CHECK(read(root / "spy-heartbeat.log").find("actuator-bridge") != std::string::npos);
  }

  // 8. Discovery-server mode cannot be secured by Fast DDS 2.9: a secured service refuses to start
  // with the keys to change (exit 2), instead of asserting or running unsecured.
  {
    const fs::path profile = root / "discovery_client.xml";
    std::ofstream(profile) << R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"><profiles>
  <participant profile_name="client" is_default_profile="true"><rtps><builtin><discovery_config>
    <discoveryProtocol>CLIENT</discoveryProtocol>
    <discoveryServersList><RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
      <metatrafficUnicastLocatorList><locator><udpv4><address>127.0.0.1</address><port>11811</port></udpv4></locator></metatrafficUnicastLocatorList>
    </RemoteServer></discoveryServersList>
  </discovery_config></builtin></rtps></participant>
</profiles></dds>)";
    const char* loopback_profile = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
    const std::string saved = loopback_profile ? loopback_profile : "";
    setenv("FASTRTPS_DEFAULT_PROFILES_FILE", profile.c_str(), 1);
    setenv("NADINE_KEYSTORE", robot.c_str(), 1);
    Child refused({nadine::system_test::bin_dir() + "/actuator-sim", "--rig", rig_path, "--paths-file",
                   (root / "ports-refused").string(), "--domain", domain},
                  root / "actuator-sim-refused.log");
    unsetenv("NADINE_KEYSTORE");
    if (saved.empty()) unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
    else setenv("FASTRTPS_DEFAULT_PROFILES_FILE", saved.c_str(), 1);
    const int code = refused.wait();
    INFO(refused.output());
    CHECK(code == 2);
    CHECK(refused.output().find("NADINE_KEYSTORE: DDS Security cannot be used with Fast DDS discovery-server mode") !=
          std::string::npos);
  }

  CHECK(bridge.stop() == 0);
  CHECK(sim.stop() == 0);
  fs::remove_all(root);  // a failure above shows the logs it needs in its messages
}
