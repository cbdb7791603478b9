// Every topic type crosses a real Fast DDS participant pair on a private domain.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <map>
#include <set>

#include "nadine/dds/endpoint.h"
#include "nadine/dds/test_participants.h"
#include "nadine/dds/topics.h"

using namespace nadine::dds;
using namespace std::chrono_literals;

namespace {


std::shared_ptr<Participant> make_participant(const std::string& name) {
  const bool writer_side = name == "writer" || name == "early" || name == "agent" || name == "best-effort-writer" ||
                           name == "wrong-type";
  return nadine::dds::testing::participant(writer_side ? "a" : "b");
}

template <class T>
void round_trip(const TopicSpec& spec, const std::function<void(T&)>& fill, const std::function<void(const T&)>& check) {
  auto a = make_participant("writer");
  auto b = make_participant("reader");
  auto pub = Publisher<T>::create(a, spec);
  REQUIRE(pub.ok());
  auto sub = Subscriber<T>::create(b, spec);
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

}  // namespace

TEST_CASE("every topic in the table has a distinct name and a known type") {
  std::set<std::string_view> names;
  for (const TopicSpec* spec : all_topics()) {
    CHECK(names.insert(spec->name).second);
    CHECK(spec->type_name.rfind("nadine::", 0) == 0);
  }
  CHECK(all_topics().size() == 18);
  CHECK(find_topic("affect/state") == &topics::kAffectState);
  CHECK(find_topic("no/such") == nullptr);
}

TEST_CASE("a publisher refuses a topic of another type") {
  auto p = make_participant("wrong-type");
  // Also once the topic exists on the participant with its right type.
  auto right = Publisher<nadine::AffectState>::create(p, topics::kAffectState);
  REQUIRE(right.ok());
  auto pub = Publisher<nadine::Utterance>::create(p, topics::kAffectState);
  REQUIRE_FALSE(pub.ok());
  CHECK(pub.error().message.find("nadine::AffectState") != std::string::npos);
}

TEST_CASE("every topic type crosses between two participants") {
  round_trip<nadine::VideoFrame>(topics::kVideoFrame, [](auto& s) { s.camera_id(3); s.encoding("jpeg"); s.data(std::vector<uint8_t>(5000, 7)); },
                                 [](const auto& s) { CHECK(s.camera_id() == 3); CHECK(s.data().size() == 5000); });
  round_trip<nadine::AudioChunk>(topics::kAudioChunk, [](auto& s) { s.mic_id(1); s.samples(std::vector<int16_t>(320, -5)); },
                                 [](const auto& s) { CHECK(s.samples().size() == 320); CHECK(s.samples()[7] == -5); });
  round_trip<nadine::FaceArray>(topics::kFaces, [](auto& s) { nadine::Face f; f.user_id("u-1"); f.bearing_deg(12.5f); s.faces().push_back(f); },
                                [](const auto& s) { REQUIRE(s.faces().size() == 1); CHECK(s.faces()[0].bearing_deg() == 12.5f); });
  round_trip<nadine::UserState>(topics::kUserState, [](auto& s) { s.user_id("u-7"); s.name("Mei"); s.present(true); },
                                [](const auto& s) { CHECK(s.name() == "Mei"); CHECK(s.present()); });
  round_trip<nadine::VoiceActivity>(topics::kVoiceActivity, [](auto& s) { s.speaking(true); s.direction_deg(-30); },
                                    [](const auto& s) { CHECK(s.speaking()); CHECK(s.direction_deg() == -30); });
  round_trip<nadine::Utterance>(topics::kUtterance, [](auto& s) { s.text("hello"); s.is_final(true); },
                                [](const auto& s) { CHECK(s.text() == "hello"); });
  round_trip<nadine::RobotResponse>(topics::kRobotResponse, [](auto& s) { s.text("Hi."); s.appraisal().emotion("happiness"); },
                                    [](const auto& s) { CHECK(s.appraisal().emotion() == "happiness"); });
  round_trip<nadine::DialogueTurn>(topics::kDialogueTurn, [](auto& s) { s.turn_id("t1"); s.role("user"); },
                                   [](const auto& s) { CHECK(s.turn_id() == "t1"); });
  round_trip<nadine::AgentStatus>(topics::kAgentStatus, [](auto& s) { s.state("thinking"); },
                                  [](const auto& s) { CHECK(s.state() == "thinking"); });
  round_trip<nadine::MemoryEvent>(topics::kMemoryEvent, [](auto& s) { s.kind("forget"); s.user_id("u-2"); },
                                  [](const auto& s) { CHECK(s.kind() == "forget"); });
  round_trip<nadine::AffectState>(topics::kAffectState, [](auto& s) { s.mood().octant("Hostile"); s.mood().pad().p(-0.25); },
                                  [](const auto& s) { CHECK(s.mood().octant() == "Hostile"); CHECK(s.mood().pad().p() == -0.25); });
  round_trip<nadine::RobotSpeech>(topics::kRobotSpeech, [](auto& s) { s.state("viseme"); s.viseme("PP"); },
                                  [](const auto& s) { CHECK(s.viseme() == "PP"); });
  round_trip<nadine::AudioChunk>(topics::kAudioOut, [](auto& s) { s.response_id("r1"); s.samples(std::vector<int16_t>(441, 3)); },
                                 [](const auto& s) { CHECK(s.response_id() == "r1"); });
  round_trip<nadine::AnimationFrame>(topics::kAnimationFrame, [](auto& s) { nadine::Channel c; c.name("jaw_open"); c.value(0.5f); s.channels().push_back(c); },
                                     [](const auto& s) { REQUIRE(s.channels().size() == 1); CHECK(s.channels()[0].name() == "jaw_open"); });
  round_trip<nadine::ActuatorState>(topics::kActuatorState, [](auto& s) { nadine::JointState j; j.name("jaw"); j.limited(true); s.joints().push_back(j); },
                                    [](const auto& s) { REQUIRE(s.joints().size() == 1); CHECK(s.joints()[0].limited()); });
  round_trip<nadine::EmergencyStop>(topics::kEmergencyStop, [](auto& s) { s.engaged(true); s.reason("test"); },
                                    [](const auto& s) { CHECK(s.engaged()); CHECK(s.reason() == "test"); });
  round_trip<nadine::Heartbeat>(topics::kHeartbeat, [](auto& s) { s.service("vision"); s.pid(42); },
                                [](const auto& s) { CHECK(s.service() == "vision"); CHECK(s.pid() == 42); });
}
