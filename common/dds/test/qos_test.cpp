// QoS as the table says, and the behaviour it promises.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <map>
#include <set>
#include <thread>

#include "nadine/dds/endpoint.h"
#include "nadine/dds/qos.h"
#include "nadine/dds/test_participants.h"
#include "nadine/dds/topics.h"

using namespace nadine::dds;
using namespace std::chrono_literals;
namespace fdds = eprosima::fastdds::dds;

namespace {
std::shared_ptr<Participant> make_participant(const std::string& name) {
  const bool writer_side = name == "writer" || name == "early" || name == "agent" || name == "best-effort-writer" ||
                           name == "wrong-type";
  return nadine::dds::testing::participant(writer_side ? "a" : "b");
}
}  // namespace

TEST_CASE("writer and reader QoS follow the topic table") {
  for (const TopicSpec* spec : all_topics()) {
    const auto w = writer_qos(spec->qos);
    const auto r = reader_qos(spec->qos);
    const bool reliable = spec->qos.reliability == Reliability::kReliable;
    CHECK((w.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS) == reliable);
    CHECK((r.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS) == reliable);
    CHECK(w.history().depth == spec->qos.history_depth);
    CHECK(w.resource_limits().max_instances >= 100000);
    CHECK(r.resource_limits().max_instances >= 100000);
    CHECK(r.resource_limits().max_samples_per_instance == spec->qos.history_depth);
    const bool latched = spec->qos.durability == Durability::kTransientLocal;
    CHECK((w.durability().kind == fdds::TRANSIENT_LOCAL_DURABILITY_QOS) == latched);
  }
  const auto frame = writer_qos(topics::kAnimationFrame.qos);
  CHECK(frame.deadline().period.seconds == 0);
  CHECK(frame.deadline().period.nanosec == 60'000'000u);
  CHECK(frame.lifespan().duration.nanosec == 50'000'000u);
  CHECK(reader_qos(topics::kHeartbeat.qos).liveliness().kind == fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS);
}

TEST_CASE("a late joiner receives the transient-local state") {
  auto a = make_participant("early");
  auto pub = Publisher<nadine::AffectState>::create(a, topics::kAffectState).value();
  nadine::AffectState state;
  state.mood().octant("Relaxed");
  REQUIRE(pub->write(state));

  auto b = make_participant("late");
  auto sub = Subscriber<nadine::AffectState>::create(b, topics::kAffectState).value();
  auto got = sub->wait_next(10s);
  REQUIRE(got.has_value());
  CHECK(got->mood().octant() == "Relaxed");
}

TEST_CASE("keep-last depth bounds what a late joiner gets") {
  auto a = make_participant("writer");
  auto pub = Publisher<nadine::AgentStatus>::create(a, topics::kAgentStatus).value();  // keep last 1
  for (const char* s : {"idle", "listening", "thinking"}) {
    nadine::AgentStatus status;
    status.state(s);
    REQUIRE(pub->write(status));
  }
  auto b = make_participant("reader");
  auto sub = Subscriber<nadine::AgentStatus>::create(b, topics::kAgentStatus).value();
  auto first = sub->wait_next(10s);
  REQUIRE(first.has_value());
  CHECK(first->state() == "thinking");
  CHECK_FALSE(sub->wait_next(300ms).has_value());
}

TEST_CASE("a deep transient-local history reaches a late joiner whole") {
  auto a = make_participant("agent");
  auto pub = Publisher<nadine::DialogueTurn>::create(a, topics::kDialogueTurn).value();
  for (int i = 0; i < 20; ++i) {
    nadine::DialogueTurn turn;
    turn.turn_id("t" + std::to_string(i));
    REQUIRE(pub->write(turn));
  }
  auto b = make_participant("memory");
  auto sub = Subscriber<nadine::DialogueTurn>::create(b, topics::kDialogueTurn).value();
  for (int i = 0; i < 20; ++i) {
    auto got = sub->wait_next(10s);
    REQUIRE(got.has_value());
    CHECK(got->turn_id() == "t" + std::to_string(i));
  }
}

TEST_CASE("a keyed topic carries more instances than the vendor default of ten") {
  // One writer, 25 people (perception/user_state is keyed by user_id): the writer keeps each
  // person's latest state and a late reader receives every one of them.
  auto a = make_participant("writer");
  auto pub = Publisher<nadine::UserState>::create(a, topics::kUserState).value();
  constexpr int kPeople = 25;
  for (int i = 0; i < kPeople; ++i) {
    nadine::UserState state;
    state.user_id("u-" + std::to_string(i));
    state.present(true);
    REQUIRE(pub->write(state));
  }
  auto b = make_participant("reader");
  auto sub = Subscriber<nadine::UserState>::create(b, topics::kUserState).value();
  std::set<std::string> seen;
  while (seen.size() < kPeople) {
    auto got = sub->wait_next(10s);
    if (!got) break;
    seen.insert(got->user_id().to_string());
  }
  CHECK(seen.size() == kPeople);
}

TEST_CASE("an incompatible QoS pair is counted") {
  // A reliable reader cannot match a best-effort writer of the same topic.
  auto a = make_participant("best-effort-writer");
  auto b = make_participant("reliable-reader");
  static const TopicSpec kReliableFrames{topics::kAnimationFrame.name, topics::kAnimationFrame.type_name,
                                         QosSpec{Reliability::kReliable, 1, Durability::kVolatile}, "", ""};
  auto pub = Publisher<nadine::AnimationFrame>::create(a, topics::kAnimationFrame).value();
  auto sub = Subscriber<nadine::AnimationFrame>::create(b, kReliableFrames).value();
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (b->counters().incompatible_qos.load() == 0 && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(10ms);  // polling a counter the middleware sets from its own thread
  }
  CHECK(b->counters().incompatible_qos.load() > 0);
  CHECK(sub->matched() == 0);
}
