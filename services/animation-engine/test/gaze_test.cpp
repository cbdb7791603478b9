#include <catch2/catch.hpp>

#include <cmath>

#include "nadine/animation/gaze.h"
#include "test_support.h"

using namespace nadine::animation;
using namespace nadine::animation::testing;
using nadine::millis;
using nadine::Nanos;

namespace {

struct GazeSim {
  const Rig& rig = nadine_rig();
  Gaze gaze;
  Timeline timeline{rig};
  Nanos now = 0;
  explicit GazeSim(std::uint64_t seed = 5) : gaze(nadine_rig(), GazeConfig{}, seed) {}

  // Advances 20 ms and returns the world gaze direction (eyes + head) from the frame.
  std::pair<double, double> step() {
    now += millis(20);
    timeline.layer(LayerId::kGaze).clear();
    gaze.update(now, 0.02, timeline.layer(LayerId::kGaze));
    std::vector<float> out;
    timeline.evaluate(now, out);
    auto value = [&](const char* name) { return static_cast<double>(out[static_cast<std::size_t>(channel(name))]); };
    auto range = [&](const char* name) { return static_cast<double>(rig.channels[static_cast<std::size_t>(channel(name))].range_deg); };
    return {value("eye_yaw") * range("eye_yaw") + value("head_yaw") * range("head_yaw"),
            value("eye_pitch") * range("eye_pitch") + value("head_pitch") * range("head_pitch")};
  }
};

}  // namespace

TEST_CASE("gaze converges on the active user's bearing with the head taking a share") {
  GazeSim sim;
  sim.gaze.set_target(GazeTarget{true, 25.0f, 5.0f});
  sim.gaze.set_agent_state(AgentState::kListening);
  std::pair<double, double> dir;
  for (int i = 0; i < 50; ++i) dir = sim.step();  // 1 s: listening starts with a look at the user
  CHECK(dir.first == Approx(25.0).margin(1.0));
  CHECK(dir.second == Approx(5.0).margin(1.0));
  CHECK(sim.gaze.head_yaw_deg() > 10.0);  // beyond 15°: the neck follows
  CHECK(sim.gaze.head_yaw_deg() < 25.0);  // the eyes cover the rest
  // The user moves: the gaze follows.
  sim.gaze.set_target(GazeTarget{true, -10.0f, 0.0f});
  for (int i = 0; i < 40; ++i) dir = sim.step();
  CHECK(sim.gaze.looking_at_user());
  CHECK(dir.first == Approx(-10.0).margin(1.0));
}

TEST_CASE("a listener looks at the user most of the time, with aversions") {
  GazeSim sim(9);
  sim.gaze.set_target(GazeTarget{true, 10.0f, 0.0f});
  sim.gaze.set_agent_state(AgentState::kListening);
  int on_user = 0, total = 0, aversions = 0;
  bool was_on = true;
  for (int i = 0; i < 3000; ++i) {  // one simulated minute
    const auto dir = sim.step();
    const bool on = std::hypot(dir.first - 10.0, dir.second) < 2.0;
    on_user += on;
    aversions += (was_on && !on);
    was_on = on;
    ++total;
  }
  const double share = static_cast<double>(on_user) / total;
  CHECK(share > 0.65);
  CHECK(share < 0.92);
  CHECK(aversions >= 6);
}

TEST_CASE("thinking averts the gaze upward and the end of a spoken turn looks back at the user") {
  GazeSim sim(4);
  sim.gaze.set_target(GazeTarget{true, 0.0f, 0.0f});
  sim.gaze.set_agent_state(AgentState::kThinking);
  int up = 0;
  for (int i = 0; i < 250; ++i) up += sim.step().second > 5.0;
  CHECK(up > 200);
  CHECK(sim.gaze.mode() == GazeMode::kThinking);

  sim.gaze.set_agent_state(AgentState::kSpeaking);
  sim.gaze.set_speech(true, 5000.0);
  int averted_at_turn_start = 0;
  for (int i = 0; i < 25; ++i) averted_at_turn_start += std::abs(sim.step().first) > 5.0;
  CHECK(averted_at_turn_start > 15);  // looks away when taking the turn
  sim.gaze.set_speech(true, 700.0);
  std::pair<double, double> dir;
  for (int i = 0; i < 15; ++i) dir = sim.step();
  CHECK(std::hypot(dir.first, dir.second) < 1.0);
}

TEST_CASE("no user: the eyes scan the scene in fixations") {
  GazeSim sim(2);
  double min_yaw = 1e9, max_yaw = -1e9;
  for (int i = 0; i < 1500; ++i) {
    const auto dir = sim.step();
    min_yaw = std::min(min_yaw, dir.first);
    max_yaw = std::max(max_yaw, dir.first);
  }
  CHECK(sim.gaze.mode() == GazeMode::kIdleScan);
  CHECK(max_yaw - min_yaw > 15.0);
  CHECK(max_yaw < 26.0);
  CHECK(min_yaw > -26.0);
}
