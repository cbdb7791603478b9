// affect-engine over DDS, end to end: an appraisal published on dialogue/robot_response changes
// the affect/state that comes back. First the adapter in-process (a ManualClock drives the
// ticks), then the affect-engine executable as a child process.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "affect_adapter.h"
#include "nadine/affect/engine_state_io.h"
#include "nadine/common/clock.h"
#include "nadine/dds/endpoint.h"
#include "nadine/dds/test_participants.h"
#include "nadine/dds/topics.h"

using namespace std::chrono_literals;
using nadine::affect::AffectAdapter;
using nadine::affect::AffectConfig;
namespace ndds = nadine::dds;

namespace {

nadine::RobotResponse response_with(const std::string& emotion, float intensity, const std::string& cause,
                                    bool last_segment) {
  nadine::RobotResponse r;
  r.response_id("r-1");
  r.utterance_id("utt-1");
  r.user_id(cause);
  r.is_last_segment(last_segment);
  r.text("How rude of you.");
  nadine::Appraisal a;
  a.emotion(emotion);
  a.intensity(intensity);
  a.cause_user_id(cause);
  r.appraisal(a);
  return r;
}

// Runs the adapter until it has seen `inputs` inputs (or 10 s of real time passed).
void process_until_inputs(AffectAdapter& adapter, std::int64_t inputs) {
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (adapter.inputs_received() < inputs && std::chrono::steady_clock::now() < end) {
    adapter.wait_for_work(100ms);
  }
  REQUIRE(adapter.inputs_received() >= inputs);
  adapter.process();
}

}  // namespace

TEST_CASE("The adapter turns an appraisal into a changed affect/state (Example 2)") {
  AffectConfig config;
  config.personality = {0.3, 0.5, 0.2, 0.4, 0.6};
  nadine::ManualClock clock(nadine::millis(1'000'000));
  auto adapter = AffectAdapter::create(ndds::testing::participant("a"), config, clock);
  REQUIRE(adapter);
  auto states = ndds::Subscriber<nadine::AffectState>::create(ndds::testing::participant("b"),
                                                              ndds::topics::kAffectState);
  REQUIRE(states);
  auto responses = ndds::Publisher<nadine::RobotResponse>::create(ndds::testing::participant("b"),
                                                                  ndds::topics::kRobotResponse);
  REQUIRE(responses);
  REQUIRE((*states)->wait_for_matched(1, 10s));
  REQUIRE((*responses)->wait_for_matched(1, 10s));

  // The first state: the default mood, no emotion.
  REQUIRE((*adapter)->process());
  const auto initial = (*states)->wait_next(10s);
  REQUIRE(initial);
  CHECK(initial->emotion().label().to_string() == "neutral");
  CHECK(initial->mood().octant().to_string() == "Exuberant");
  CHECK(initial->mood().strength().to_string() == "moderate");
  CHECK(initial->mood().pad().p() == Approx(0.164).margin(1e-9));
  CHECK(initial->default_mood().a() == Approx(0.507).margin(1e-9));
  CHECK(initial->personality().neuroticism() == 0.6);
  CHECK(initial->stamp() == nadine::millis(1'000'000));

  // A non-final segment's appraisal is ignored; the final one is fed in.
  REQUIRE((*responses)->write(response_with("fear", 0.9f, "u1", false)));
  REQUIRE((*responses)->write(response_with("anger", 0.8f, "u1", true)));
  process_until_inputs(**adapter, 1);
  const auto angry = (*states)->wait_for(
      [](const nadine::AffectState& s) { return s.emotion().label().to_string() != "neutral"; }, 10s);
  REQUIRE(angry);
  CHECK(angry->emotion().label().to_string() == "anger");
  // 0.8f is not 0.8: the margin covers the float on the wire.
  CHECK(angry->emotion().intensity() == Approx(0.867582).margin(1e-6));
  CHECK(angry->emotion().pad().p() == Approx(-0.51).margin(1e-12));
  CHECK(angry->mood().pad().p() == Approx(0.164).margin(1e-9));  // the mood moves on the tick
  CHECK((*adapter)->inputs_received() == 1);

  // One tick later the mood has moved toward anger as in Example 2.
  clock.advance_ms(500);
  REQUIRE((*adapter)->process());
  const auto ticked = (*states)->wait_next(10s);
  REQUIRE(ticked);
  CHECK(ticked->mood().pad().p() == Approx(0.153901).margin(1e-6));
  CHECK(ticked->mood().pad().a() == Approx(0.508244).margin(1e-6));
  CHECK(ticked->mood().pad().d() == Approx(0.153468).margin(1e-6));
  CHECK(ticked->stamp() == nadine::millis(1'000'500));
}

TEST_CASE("The affect-engine executable publishes its state and reacts to appraisals") {
  const char* bin_dir = std::getenv("NADINE_BIN_DIR");
  const std::string bin = std::string(bin_dir ? bin_dir : NADINE_BINARY_DIR "/bin") + "/affect-engine";
  const std::string config_path = NADINE_BINARY_DIR "/affect_dds_test_config.yaml";
  const std::string state_path = NADINE_BINARY_DIR "/affect_dds_test_state.json";
  std::remove(state_path.c_str());
  {
    std::ofstream config(config_path);
    config << "affect:\n  personality: {O: 0.0, C: 0.0, E: 0.0, A: 0.0, N: 0.0}\n  tick_ms: 100\n"
              "  emotion_decay_ms: 10000\n  state_file: "
           << state_path << "\n";
  }
  auto states = ndds::Subscriber<nadine::AffectState>::create(ndds::testing::participant("b"),
                                                              ndds::topics::kAffectState);
  REQUIRE(states);
  auto responses = ndds::Publisher<nadine::RobotResponse>::create(ndds::testing::participant("b"),
                                                                  ndds::topics::kRobotResponse);
  REQUIRE(responses);

  const std::string domain = std::to_string(ndds::testing::test_domain());
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    execl(bin.c_str(), bin.c_str(), "--config", config_path.c_str(), "--domain", domain.c_str(),
          "--log-level", "warn", static_cast<char*>(nullptr));
    _exit(127);
  }

  // The latched first state: a neutral personality rests at the origin.
  const auto first = (*states)->wait_next(20s);
  REQUIRE(first);
  CHECK(first->mood().octant().to_string() == "Neutral");
  REQUIRE((*responses)->wait_for_matched(1, 20s));
  REQUIRE((*responses)->write(response_with("anger", 0.9f, "u-7", true)));
  const auto angry = (*states)->wait_for(
      [](const nadine::AffectState& s) { return s.emotion().label().to_string() == "anger"; }, 20s);
  REQUIRE(angry);
  // For a neutral personality the first tick after anger already reads Hostile (spec §15.3).
  const auto hostile = (*states)->wait_for(
      [](const nadine::AffectState& s) { return s.mood().octant().to_string() == "Hostile"; }, 20s);
  REQUIRE(hostile);
  CHECK(hostile->mood().pad().p() < 0.0);

  REQUIRE(kill(child, SIGTERM) == 0);
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);

  // On SIGTERM the service saved its state: a hostile mood, under the configured model.
  nadine::ConfigNode root = nadine::ConfigNode::load_file(config_path, false);
  const AffectConfig config = nadine::affect::read_affect_config(root.child("affect"));
  const auto saved = nadine::affect::load_state_file(state_path, nadine::affect::settings_hash(config.model));
  REQUIRE(saved);
  CHECK(saved->mood[0] < 0.0);
  CHECK(saved->now_ms > 0);
}
