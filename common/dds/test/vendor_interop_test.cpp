// Fast DDS and Cyclone DDS participants of nadine::dds in one mesh: every topic type, keyed topics
// (a short key and an MD5-hashed one), transient-local history for late joiners, a fragmented
// 1 MiB frame and disposes, each way. Plus the vendor selection and its configuration errors.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>

#include "nadine/common/config.h"
#include "nadine/dds/endpoint.h"
#include "nadine/dds/service_node.h"
#include "nadine/dds/test_participants.h"
#include "nadine/dds/topics.h"

using namespace nadine::dds;
using namespace std::chrono_literals;

namespace {

// One participant per vendor for the whole binary (Fast DDS allots participant ids from a small
// range), released when the Catch2 run ends.
std::shared_ptr<Participant> on(Vendor vendor) {
  auto p = testing::participant("interop", vendor);
  REQUIRE(p->vendor() == vendor);
  return p;
}

struct Direction {
  Vendor writer;
  Vendor reader;
  std::string name() const { return std::string(vendor_name(writer)) + " -> " + std::string(vendor_name(reader)); }
};
const Direction kBothWays[] = {{Vendor::kFastDds, Vendor::kCycloneDds}, {Vendor::kCycloneDds, Vendor::kFastDds}};

template <class T>
void round_trip(const Direction& way, const TopicSpec& spec, const std::function<void(T&)>& fill,
                const std::function<void(const T&)>& check) {
  INFO(way.name() << " on " << spec.name);
  auto pub = Publisher<T>::create(on(way.writer), spec);
  REQUIRE(pub.ok());
  auto sub = Subscriber<T>::create(on(way.reader), spec);
  REQUIRE(sub.ok());
  REQUIRE((*pub)->wait_for_matched(1, 10s));
  REQUIRE((*sub)->wait_for_matched(1, 10s));
  T sample;
  fill(sample);
  // Best-effort topics may drop a sample written right at match time: write until one arrives.
  std::optional<T> got;
  for (int attempt = 0; attempt < 50 && !got; ++attempt) {
    REQUIRE((*pub)->write(sample));
    got = (*sub)->wait_next(200ms);
  }
  REQUIRE(got.has_value());
  check(*got);
}

// Sets an environment variable for one scope.
struct ScopedEnv {
  std::string name;
  std::optional<std::string> old;
  ScopedEnv(std::string n, const char* value) : name(std::move(n)) {
    if (const char* v = std::getenv(name.c_str())) old = v;
    if (value) setenv(name.c_str(), value, 1); else unsetenv(name.c_str());
  }
  ~ScopedEnv() {
    if (old) setenv(name.c_str(), old->c_str(), 1); else unsetenv(name.c_str());
  }
};

}  // namespace

TEST_CASE("every topic type crosses between Fast DDS and Cyclone DDS, each way") {
  for (const Direction& way : kBothWays) {
    round_trip<nadine::VideoFrame>(way, topics::kVideoFrame, [](auto& s) { s.camera_id(3); s.width(640); s.encoding("jpeg"); s.data(std::vector<uint8_t>(5000, 7)); },
                                   [](const auto& s) { CHECK(s.camera_id() == 3); CHECK(s.width() == 640u); CHECK(s.encoding() == "jpeg"); CHECK(s.data() == std::vector<uint8_t>(5000, 7)); });
    round_trip<nadine::AudioChunk>(way, topics::kAudioChunk, [](auto& s) { s.mic_id(1); s.samples(std::vector<int16_t>(320, -5)); },
                                   [](const auto& s) { CHECK(s.mic_id() == 1); CHECK(s.samples() == std::vector<int16_t>(320, -5)); });
    round_trip<nadine::FaceArray>(way, topics::kFaces, [](auto& s) { nadine::Face f; f.user_id("u-1"); f.bearing_deg(12.5f); s.faces().push_back(f); s.faces().push_back(f); },
                                  [](const auto& s) { REQUIRE(s.faces().size() == 2); CHECK(s.faces()[1].user_id() == "u-1"); CHECK(s.faces()[0].bearing_deg() == 12.5f); });
    round_trip<nadine::UserState>(way, topics::kUserState, [](auto& s) { s.user_id("u-7"); s.name("Mei"); s.present(true); s.last_seen(-12345678901LL); },
                                  [](const auto& s) { CHECK(s.user_id() == "u-7"); CHECK(s.name() == "Mei"); CHECK(s.present()); CHECK(s.last_seen() == -12345678901LL); });
    round_trip<nadine::VoiceActivity>(way, topics::kVoiceActivity, [](auto& s) { s.speaking(true); s.direction_deg(-30); },
                                      [](const auto& s) { CHECK(s.speaking()); CHECK(s.direction_deg() == -30); });
    round_trip<nadine::Utterance>(way, topics::kUtterance, [](auto& s) { s.text("héllo, wörld"); s.is_final(true); },
                                  [](const auto& s) { CHECK(s.text() == "héllo, wörld"); CHECK(s.is_final()); });
    round_trip<nadine::RobotResponse>(way, topics::kRobotResponse, [](auto& s) { s.text("Hi."); s.appraisal().emotion("happiness"); },
                                      [](const auto& s) { CHECK(s.text() == "Hi."); CHECK(s.appraisal().emotion() == "happiness"); });
    round_trip<nadine::DialogueTurn>(way, topics::kDialogueTurn, [](auto& s) { s.turn_id("t1"); s.role("user"); },
                                     [](const auto& s) { CHECK(s.turn_id() == "t1"); CHECK(s.role() == "user"); });
    round_trip<nadine::AgentStatus>(way, topics::kAgentStatus, [](auto& s) { s.state("thinking"); },
                                    [](const auto& s) { CHECK(s.state() == "thinking"); });
    round_trip<nadine::MemoryEvent>(way, topics::kMemoryEvent, [](auto& s) { s.kind("forget"); s.user_id("u-2"); },
                                    [](const auto& s) { CHECK(s.kind() == "forget"); CHECK(s.user_id() == "u-2"); });
    round_trip<nadine::AffectState>(way, topics::kAffectState, [](auto& s) { s.mood().octant("Hostile"); s.mood().pad().p(-0.25); },
                                    [](const auto& s) { CHECK(s.mood().octant() == "Hostile"); CHECK(s.mood().pad().p() == -0.25); });
    round_trip<nadine::RobotSpeech>(way, topics::kRobotSpeech, [](auto& s) { s.state("viseme"); s.viseme("PP"); },
                                    [](const auto& s) { CHECK(s.state() == "viseme"); CHECK(s.viseme() == "PP"); });
    round_trip<nadine::AnimationFrame>(way, topics::kAnimationFrame, [](auto& s) { nadine::Channel c; c.name("jaw_open"); c.value(0.5f); s.channels().push_back(c); },
                                       [](const auto& s) { REQUIRE(s.channels().size() == 1); CHECK(s.channels()[0].name() == "jaw_open"); CHECK(s.channels()[0].value() == 0.5f); });
    round_trip<nadine::ActuatorState>(way, topics::kActuatorState, [](auto& s) { nadine::JointState j; j.name("jaw"); j.limited(true); s.joints().push_back(j); },
                                      [](const auto& s) { REQUIRE(s.joints().size() == 1); CHECK(s.joints()[0].name() == "jaw"); CHECK(s.joints()[0].limited()); });
    round_trip<nadine::EmergencyStop>(way, topics::kEmergencyStop, [](auto& s) { s.engaged(true); s.reason("test"); },
                                      [](const auto& s) { CHECK(s.engaged()); CHECK(s.reason() == "test"); });
    round_trip<nadine::Heartbeat>(way, topics::kHeartbeat, [](auto& s) { s.service("vision"); s.pid(42); s.state(2); },
                                  [](const auto& s) { CHECK(s.service() == "vision"); CHECK(s.pid() == 42u); CHECK(s.state() == 2); });
  }
}

TEST_CASE("keyed topics keep their instances apart across vendors: short keys and MD5-hashed keys") {
  for (const Direction& way : kBothWays) {
    INFO(way.name());
    // user_state: a string<11> key, sent as itself in the key hash; heartbeat: string<32>, MD5'd.
    auto users_out = Publisher<nadine::UserState>::create(on(way.writer), topics::kUserState).value();
    auto users_in = Subscriber<nadine::UserState>::create(on(way.reader), topics::kUserState).value();
    auto beats_out = Publisher<nadine::Heartbeat>::create(on(way.writer), topics::kHeartbeat).value();
    auto beats_in = Subscriber<nadine::Heartbeat>::create(on(way.reader), topics::kHeartbeat).value();
    REQUIRE(users_out->wait_for_matched(1, 10s));
    REQUIRE(users_in->wait_for_matched(1, 10s));
    REQUIRE(beats_out->wait_for_matched(1, 10s));
    REQUIRE(beats_in->wait_for_matched(1, 10s));
    constexpr int kInstances = 25;  // more than Fast DDS's default of ten instances
    for (int i = 0; i < kInstances; ++i) {
      nadine::UserState u;
      u.user_id("u-" + std::to_string(i));
      u.name("person " + std::to_string(i));
      REQUIRE(users_out->write(u));
      nadine::Heartbeat hb;
      hb.service("service-with-a-long-name-" + std::to_string(i));
      hb.pid(static_cast<uint32_t>(1000 + i));
      REQUIRE(beats_out->write(hb));
    }
    std::set<std::string> users, services;
    while (users.size() < kInstances) {
      auto got = users_in->wait_next(10s);
      REQUIRE(got.has_value());
      CHECK(got->name() == "person " + got->user_id().to_string().substr(2));
      users.insert(got->user_id().to_string());
    }
    while (services.size() < kInstances) {
      auto got = beats_in->wait_next(10s);
      REQUIRE(got.has_value());
      CHECK(got->pid() == 1000u + static_cast<uint32_t>(std::stoi(got->service().to_string().substr(25))));
      services.insert(got->service().to_string());
    }
    CHECK(users.size() == kInstances);
    CHECK(services.size() == kInstances);

    // A dispose of one instance crosses (its own message kind) and the other instances keep flowing.
    nadine::Heartbeat gone;
    gone.service("service-with-a-long-name-3");
    REQUIRE(beats_out->dispose(gone));
    nadine::Heartbeat later;
    later.service("service-with-a-long-name-4");
    later.pid(4444);
    REQUIRE(beats_out->write(later));
    auto after = beats_in->wait_for([](const nadine::Heartbeat& h) { return h.pid() == 4444u; }, 10s);
    REQUIRE(after.has_value());
    CHECK(after->service() == "service-with-a-long-name-4");
  }
}

TEST_CASE("a late joiner of the other vendor receives the transient-local history") {
  for (const Direction& way : kBothWays) {
    INFO(way.name());
    // dialogue/turn keeps the last 1000; user_state the last one per person.
    static const TopicSpec kTurns{"test/interop_turns", topics::kDialogueTurn.type_name, topics::kDialogueTurn.qos, "", ""};
    static const TopicSpec kUsers{"test/interop_users", topics::kUserState.type_name, topics::kUserState.qos, "user_id", ""};
    const TopicSpec& turns_spec = kTurns;
    // Distinct topic names per direction: the first direction's writers are gone, but their
    // history must not be what the second direction's reader sees.
    static const TopicSpec kTurns2{"test/interop_turns2", topics::kDialogueTurn.type_name, topics::kDialogueTurn.qos, "", ""};
    static const TopicSpec kUsers2{"test/interop_users2", topics::kUserState.type_name, topics::kUserState.qos, "user_id", ""};
    const bool first = way.writer == Vendor::kFastDds;
    auto turns = Publisher<nadine::DialogueTurn>::create(on(way.writer), first ? turns_spec : kTurns2).value();
    auto users = Publisher<nadine::UserState>::create(on(way.writer), first ? kUsers : kUsers2).value();
    for (int i = 0; i < 20; ++i) {
      nadine::DialogueTurn turn;
      turn.turn_id("t" + std::to_string(i));
      REQUIRE(turns->write(turn));
    }
    for (int i = 0; i < 3; ++i) {
      for (const char* who : {"u-a", "u-b"}) {
        nadine::UserState u;
        u.user_id(who);
        u.name(std::string(who) + "#" + std::to_string(i));
        REQUIRE(users->write(u));
      }
    }
    // Created only now: everything it gets is history.
    auto late_turns = Subscriber<nadine::DialogueTurn>::create(on(way.reader), first ? turns_spec : kTurns2).value();
    auto late_users = Subscriber<nadine::UserState>::create(on(way.reader), first ? kUsers : kUsers2).value();
    for (int i = 0; i < 20; ++i) {
      auto got = late_turns->wait_next(10s);
      REQUIRE(got.has_value());
      CHECK(got->turn_id() == "t" + std::to_string(i));
    }
    std::set<std::string> latest;
    for (int i = 0; i < 2; ++i) {
      auto got = late_users->wait_next(10s);
      REQUIRE(got.has_value());
      latest.insert(got->name());
    }
    CHECK(latest == std::set<std::string>{"u-a#2", "u-b#2"});  // keep-last 1 per instance
    CHECK_FALSE(late_users->wait_next(300ms).has_value());
  }
}

TEST_CASE("a fragmented 1 MiB frame crosses between vendors intact") {
  std::vector<uint8_t> pixels(1 << 20);
  for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<uint8_t>((i * 131) >> 3);
  static const TopicSpec kReliableFrames{"test/interop_frames", topics::kVideoFrame.type_name,
                                         QosSpec{Reliability::kReliable, 2, Durability::kVolatile}, "camera_id", ""};
  for (const Direction& way : kBothWays) {
    round_trip<nadine::VideoFrame>(way, kReliableFrames, [&](auto& s) { s.camera_id(9); s.seq(77); s.data(pixels); },
                                   [&](const auto& s) { CHECK(s.seq() == 77u); CHECK(s.data() == pixels); });
  }
}

TEST_CASE("an incompatible QoS pair across vendors is counted on both sides") {
  static const TopicSpec kReliableFrames{"test/interop_incompatible", topics::kAnimationFrame.type_name,
                                         QosSpec{Reliability::kReliable, 1, Durability::kVolatile}, "", ""};
  static const TopicSpec kBestEffortFrames{"test/interop_incompatible", topics::kAnimationFrame.type_name,
                                           QosSpec{Reliability::kBestEffort, 1, Durability::kVolatile}, "", ""};
  auto fast = on(Vendor::kFastDds);
  auto cyclone = on(Vendor::kCycloneDds);
  const auto fast_before = fast->counters().incompatible_qos.load();
  const auto cyclone_before = cyclone->counters().incompatible_qos.load();
  auto pub = Publisher<nadine::AnimationFrame>::create(cyclone, kBestEffortFrames).value();
  auto sub = Subscriber<nadine::AnimationFrame>::create(fast, kReliableFrames).value();
  const auto end = std::chrono::steady_clock::now() + 10s;
  while ((fast->counters().incompatible_qos.load() == fast_before ||
          cyclone->counters().incompatible_qos.load() == cyclone_before) &&
         std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(10ms);  // polling counters the middleware sets from its own threads
  }
  CHECK(fast->counters().incompatible_qos.load() > fast_before);
  CHECK(cyclone->counters().incompatible_qos.load() > cyclone_before);
  CHECK(sub->matched() == 0);
  CHECK(pub->matched() == 0);
}

TEST_CASE("the vendor comes from NADINE_DDS_VENDOR, else dds.vendor, and a bad value names its key") {
  CHECK(parse_vendor("fastdds") == Vendor::kFastDds);
  CHECK(parse_vendor("cyclonedds") == Vendor::kCycloneDds);
  CHECK_FALSE(parse_vendor("cyclone").has_value());
  {
    ScopedEnv env("NADINE_DDS_VENDOR", "cyclonedds");
    CHECK(process_vendor() == Vendor::kCycloneDds);
  }
  {
    ScopedEnv env("NADINE_DDS_VENDOR", "fastdds");
    CHECK(process_vendor() == Vendor::kFastDds);
    auto p = Participant::create(testing::test_domain(), "vendor-from-env");
    REQUIRE(p.ok());
    CHECK(p.value()->vendor() == Vendor::kFastDds);
  }
  {
    ScopedEnv env("NADINE_DDS_VENDOR", "opensplice");
    try {
      (void)Participant::create(testing::test_domain(), "never-created");
      FAIL("a participant was created with NADINE_DDS_VENDOR=opensplice");
    } catch (const nadine::ConfigError& e) {
      CHECK(std::string(e.what()).find("NADINE_DDS_VENDOR") != std::string::npos);
    }
  }
  try {
    configure_vendor("cyclone");
    FAIL("configure_vendor accepted 'cyclone'");
  } catch (const nadine::ConfigError& e) {
    CHECK(std::string(e.what()).find("dds.vendor") != std::string::npos);
  }
}

TEST_CASE("run_service refuses an unknown dds.vendor with exit 2 before any DDS call") {
  ScopedEnv env("NADINE_DDS_VENDOR", nullptr);
  const auto dir = std::filesystem::temp_directory_path() / ("nadine-vendor-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto config = dir / "robot.yaml";
  std::ofstream(config) << "robot:\n  name: test\n  data_dir: " << dir.string() << "\ndds:\n  vendor: zenoh\n";
  std::string path = config.string();
  const char* argv[] = {"vendor-test", "--config", path.c_str()};
  bool body_ran = false;
  const int code = run_service(3, const_cast<char**>(argv), "vendor-test", [&](ServiceContext&) {
    body_ran = true;
    return 0;
  });
  CHECK(code == 2);
  CHECK_FALSE(body_ran);
  std::filesystem::remove_all(dir);
}
