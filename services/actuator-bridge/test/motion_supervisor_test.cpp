// Watchdog, e-stop and the "no input gets past the limits" property at the supervisor level, on a
// manual clock.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "nadine/actuator/motion_supervisor.h"

using namespace nadine::actuator;
using nadine::ConfigNode;
using nadine::ManualClock;
using nadine::millis;

namespace {

const char* kRig = R"(
controllers:
  - {name: face, protocol: maestro, port: /dev/null}
  - {name: neck, protocol: dynamixel, port: /dev/null}
joints:
  - {name: jaw_open, bus: face, address: 7, neutral: 1100, min: 1100, max: 1750, normalised_min: 0, max_velocity: 6, max_acceleration: 150, safe: 0}
  - {name: eye_yaw, bus: face, address: 0, neutral: 1500, min: 1100, max: 1800, inverted: true, max_velocity: 12, max_acceleration: 300}
  - {name: lid_left, bus: face, address: 2, neutral: 1100, min: 1100, max: 1900, normalised_min: 0, max_velocity: 15, max_acceleration: 600, safe: 0.75}
  - {name: head_yaw, bus: neck, address: 1, neutral: 2048, min: 1536, max: 2560, max_velocity: 1.5, max_acceleration: 8, safe: 0}
)";

struct Fixture {
  explicit Fixture(const std::string& bridge_yaml = "{}")
      : rig(read_rig_config(ConfigNode::parse(kRig))),
        config(read_bridge_config(ConfigNode::parse(bridge_yaml))),
        supervisor(rig, config, clock) {}

  const std::vector<JointCommand>& tick() {
    clock.advance(nadine::kNanosPerSecond / static_cast<long>(config.tick_hz));
    return supervisor.tick();
  }
  FrameVerdict send(std::uint64_t seq, std::vector<ChannelValue> channels) {
    return supervisor.on_frame(AnimationFrame{seq, clock.now(), std::move(channels)});
  }

  ManualClock clock{millis(1000)};
  RigConfig rig;
  BridgeConfig config;
  MotionSupervisor supervisor;
};

// Checks one tick's commands against each joint's position, velocity and acceleration limits.
struct LimitChecker {
  const RigConfig& rig;
  double dt;
  std::vector<double> position;
  std::vector<double> velocity;

  LimitChecker(const RigConfig& r, double step, const std::vector<JointLimiter>& start) : rig(r), dt(step) {
    for (const auto& l : start) {
      position.push_back(l.position());
      velocity.push_back(l.velocity());
    }
  }

  void check(const std::vector<JointCommand>& commands) {
    for (std::size_t i = 0; i < commands.size(); ++i) {
      const JointConfig& j = rig.joints[i];
      const JointCommand& c = commands[i];
      INFO(j.name << " prev " << position[i] << " v_prev " << velocity[i] << " now " << c.commanded
                  << " target " << c.target << " powered " << c.powered);
      REQUIRE(std::isfinite(c.commanded));
      REQUIRE(c.commanded >= j.lower() - 1e-9);
      REQUIRE(c.commanded <= j.upper() + 1e-9);
      REQUIRE(c.device >= j.min - 1e-6);
      REQUIRE(c.device <= j.max + 1e-6);
      const double v = (c.commanded - position[i]) / dt;
      REQUIRE(std::abs(v) <= j.max_velocity + 1e-6);
      if (c.powered) REQUIRE(std::abs(v - velocity[i]) <= j.max_acceleration * dt + 1e-6);
      position[i] = c.commanded;
      velocity[i] = c.powered ? v : 0.0;
    }
  }
};

}  // namespace

TEST_CASE("Random and hostile frames never produce a command outside the limits (seeded)") {
  Fixture f("{estop_mode: relax}");
  f.supervisor.activate();
  LimitChecker checker(f.rig, f.supervisor.dt(), f.supervisor.limiters());
  std::mt19937_64 rng(42);
  const std::vector<std::string> names = {"jaw_open", "eye_yaw", "lid_left", "head_yaw", "unknown", ""};
  const double specials[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(), 1e300, -1e300, 2.0, -2.0};
  std::uint64_t seq = 0;
  for (int tick = 0; tick < 20000; ++tick) {
    // Sometimes nothing (watchdog), sometimes a flood of frames in one tick.
    const int frames = std::uniform_int_distribution<int>(0, 10)(rng) < 2 ? 0 : std::uniform_int_distribution<int>(1, 30)(rng);
    for (int k = 0; k < frames; ++k) {
      std::vector<ChannelValue> channels;
      const int n = std::uniform_int_distribution<int>(0, 8)(rng);
      for (int c = 0; c < n; ++c) {
        ChannelValue v;
        v.name = names[std::uniform_int_distribution<std::size_t>(0, names.size() - 1)(rng)];
        v.value = std::uniform_int_distribution<int>(0, 3)(rng) == 0
                      ? specials[std::uniform_int_distribution<std::size_t>(0, std::size(specials) - 1)(rng)]
                      : std::uniform_real_distribution<double>(-1.5, 1.5)(rng);
        channels.push_back(v);
      }
      // Mostly increasing sequence numbers, with duplicates and reversals.
      const int jump = std::uniform_int_distribution<int>(-3, 5)(rng);
      seq = static_cast<std::uint64_t>(std::max<std::int64_t>(0, static_cast<std::int64_t>(seq) + jump));
      (void)f.send(seq, channels);
    }
    if (std::uniform_int_distribution<int>(0, 500)(rng) == 0) f.supervisor.on_estop({true, "fuzz", f.clock.now()});
    if (std::uniform_int_distribution<int>(0, 300)(rng) == 0) f.supervisor.on_estop({false, "", f.clock.now()});
    if (std::uniform_int_distribution<int>(0, 400)(rng) == 0) (void)f.supervisor.enable_motion();
    // Occasionally a long gap, so the watchdog paths run too.
    if (std::uniform_int_distribution<int>(0, 1000)(rng) == 0) f.clock.advance(millis(300));
    INFO("tick " << tick << " mode " << to_string(f.supervisor.mode()));
    checker.check(f.tick());
  }
  CHECK(f.supervisor.stats().values_rejected > 0);
  CHECK(f.supervisor.stats().frames_out_of_order > 0);
  CHECK(f.supervisor.stats().unknown_channels == 2);
}

TEST_CASE("Watchdog holds stale frames and reaches the safe pose in time") {
  Fixture f;
  f.supervisor.activate();
  std::uint64_t seq = 0;
  // Drive every joint to the far end of its range.
  for (int i = 0; i < 200; ++i) {
    (void)f.send(++seq, {{"jaw_open", 1.0}, {"eye_yaw", -1.0}, {"lid_left", 0.0}, {"head_yaw", 1.0}});
    f.tick();
  }
  REQUIRE(f.supervisor.mode() == MotionMode::kFollowing);
  const double far_head = f.supervisor.limiters()[3].position();
  REQUIRE(far_head == Approx(0.98));

  // Frames stop. Past hold_after: holding where it was.
  const nadine::Nanos stopped = f.clock.now();
  while (f.clock.now() - stopped <= millis(f.config.hold_after_ms)) f.tick();
  CHECK(f.supervisor.mode() == MotionMode::kHolding);
  CHECK(f.supervisor.limiters()[3].position() == Approx(far_head));
  CHECK(f.supervisor.faults().empty());

  // Past safe_after: easing to the safe pose, with a fault.
  while (f.clock.now() - stopped <= millis(f.config.safe_after_ms)) f.tick();
  CHECK(f.supervisor.mode() == MotionMode::kSafePose);
  REQUIRE(f.supervisor.faults() == std::vector<std::string>{"frames_lost"});

  // Bound: the longest distance at the safe speed, plus the time to reach that speed, plus a tick.
  double bound_s = 0;
  for (const JointConfig& j : f.rig.joints) {
    const double v = std::min(j.max_velocity, f.config.safe_velocity);
    bound_s = std::max(bound_s, (j.upper() - j.lower()) / v + 2 * v / j.max_acceleration + 2 * f.supervisor.dt());
  }
  const nadine::Nanos deadline = stopped + millis(f.config.safe_after_ms) + static_cast<nadine::Nanos>(bound_s * 1e9);
  while (!f.supervisor.at_safe_pose() && f.clock.now() <= deadline) f.tick();
  CHECK(f.supervisor.at_safe_pose());
  CHECK(f.clock.now() <= deadline);
  CHECK(f.supervisor.limiters()[2].position() == Approx(0.75));  // lids at their safe opening

  // Frames come back: the joints follow again and the fault clears.
  (void)f.send(++seq, {{"head_yaw", 0.5}});
  f.tick();
  CHECK(f.supervisor.mode() == MotionMode::kFollowing);
  CHECK(f.supervisor.faults().empty());
}

TEST_CASE("Watchdog eases to the safe pose when no frame ever arrives") {
  Fixture f;
  f.supervisor.activate({0.0, 0.9, 0.1, -0.9});
  for (int i = 0; i < 5; ++i) f.tick();
  CHECK(f.supervisor.mode() == MotionMode::kActivating);
  for (int i = 0; i < 20; ++i) f.tick();
  CHECK(f.supervisor.mode() == MotionMode::kSafePose);
  CHECK(f.supervisor.faults() == std::vector<std::string>{"no_frames"});
}

TEST_CASE("E-stop hold stops the joints, ignores frames and latches until released and re-enabled") {
  Fixture f("{estop_resume: explicit}");
  f.supervisor.activate();
  std::uint64_t seq = 0;
  for (int i = 0; i < 20; ++i) {
    (void)f.send(++seq, {{"head_yaw", 1.0}});
    f.tick();
  }
  REQUIRE(f.supervisor.limiters()[3].velocity() > 0.5);
  f.supervisor.on_estop({true, "button", f.clock.now()});
  const double stop = f.supervisor.limiters()[3].stopping_point();
  for (int i = 0; i < 100; ++i) {
    CHECK(f.send(++seq, {{"head_yaw", -1.0}}) == FrameVerdict::kIgnoredEstop);
    f.tick();
  }
  CHECK(f.supervisor.mode() == MotionMode::kEstopHold);
  CHECK(f.supervisor.limiters()[3].position() == Approx(stop));
  CHECK(f.supervisor.limiters()[3].velocity() == Approx(0.0).margin(1e-9));
  CHECK(f.supervisor.faults() == std::vector<std::string>{"estop: button"});

  // Release alone does not move anything.
  f.supervisor.on_estop({false, "", f.clock.now()});
  for (int i = 0; i < 2; ++i) {
    CHECK(f.send(++seq, {{"head_yaw", -1.0}}) == FrameVerdict::kAccepted);
    f.tick();
  }
  CHECK(f.supervisor.mode() == MotionMode::kAwaitEnable);
  CHECK(f.supervisor.limiters()[3].position() == Approx(stop));

  // The explicit enable: motion resumes from the last commanded value toward the fresh frame.
  CHECK(f.supervisor.enable_motion());
  (void)f.send(++seq, {{"head_yaw", -1.0}});
  f.tick();
  CHECK(f.supervisor.mode() == MotionMode::kFollowing);
  CHECK(f.supervisor.limiters()[3].position() < stop);
  CHECK(f.supervisor.limiters()[3].position() > stop - 0.1);
}

TEST_CASE("E-stop relax turns the power off and a fresh frame after release resumes") {
  Fixture f("{estop_mode: relax}");
  f.supervisor.activate();
  std::uint64_t seq = 0;
  (void)f.send(++seq, {{"eye_yaw", 0.5}});
  f.tick();
  f.supervisor.on_estop({true, "", f.clock.now()});
  f.tick();
  for (const JointCommand& c : f.supervisor.tick()) CHECK_FALSE(c.powered);
  CHECK(f.supervisor.mode() == MotionMode::kEstopRelax);
  CHECK(f.supervisor.faults() == std::vector<std::string>{"estop: engaged"});
  f.supervisor.on_estop({false, "", f.clock.now()});
  f.tick();
  CHECK(f.supervisor.mode() == MotionMode::kAwaitEnable);
  (void)f.send(++seq, {{"eye_yaw", 0.5}});
  const auto& commands = f.supervisor.tick();
  CHECK(f.supervisor.mode() == MotionMode::kFollowing);
  for (const JointCommand& c : commands) CHECK(c.powered);
}

TEST_CASE("Out-of-order frames are dropped, a restarted stream is accepted once stale") {
  Fixture f;
  f.supervisor.activate();
  CHECK(f.send(10, {{"eye_yaw", 0.1}}) == FrameVerdict::kAccepted);
  CHECK(f.send(9, {{"eye_yaw", 0.9}}) == FrameVerdict::kOutOfOrder);
  CHECK(f.send(10, {{"eye_yaw", 0.9}}) == FrameVerdict::kOutOfOrder);
  f.clock.advance(millis(f.config.hold_after_ms + 1));
  CHECK(f.send(0, {{"eye_yaw", 0.2}}) == FrameVerdict::kAccepted);
}

TEST_CASE("Deactivation ramps to the safe pose, then powers off") {
  Fixture f;
  f.supervisor.activate();
  for (std::uint64_t seq = 1; seq < 100; ++seq) {
    (void)f.send(seq, {{"head_yaw", 0.9}, {"jaw_open", 0.8}});
    f.tick();
  }
  f.supervisor.deactivate();
  CHECK(f.send(200, {{"head_yaw", 0.9}}) == FrameVerdict::kIgnoredInactive);
  int ticks = 0;
  while (!f.supervisor.deactivated() && ticks < 1000) {
    f.tick();
    ++ticks;
  }
  CHECK(f.supervisor.deactivated());
  CHECK(f.supervisor.limiters()[3].position() == Approx(0.0).margin(1e-9));
  for (const JointCommand& c : f.supervisor.tick()) CHECK_FALSE(c.powered);
}

TEST_CASE("Deactivation under a latched e-stop powers off at once without moving") {
  Fixture f;
  f.supervisor.activate();
  for (std::uint64_t seq = 1; seq < 20; ++seq) {
    (void)f.send(seq, {{"head_yaw", 0.9}});
    f.tick();
  }
  f.supervisor.on_estop({true, "button", f.clock.now()});
  f.tick();
  const double held = f.supervisor.limiters()[3].position();
  f.supervisor.deactivate();
  CHECK(f.supervisor.deactivated());
  for (const JointCommand& c : f.tick()) CHECK_FALSE(c.powered);
  CHECK(f.supervisor.limiters()[3].position() == held);
}
