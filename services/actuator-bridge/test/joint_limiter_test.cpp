// The limiter's promise, checked against random and hostile targets with a seeded generator.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "nadine/actuator/joint_limiter.h"

using namespace nadine::actuator;

namespace {

constexpr double kEps = 1e-9;

// Checks every tick against the limits; returns the number of ticks checked.
struct Checker {
  JointLimits limits;
  double dt;
  double previous_position;
  double previous_velocity = 0.0;

  void check(const LimiterStep& s) {
    REQUIRE(std::isfinite(s.commanded));
    REQUIRE(s.commanded >= limits.lower - kEps);
    REQUIRE(s.commanded <= limits.upper + kEps);
    const double v = (s.commanded - previous_position) / dt;
    REQUIRE(std::abs(v) <= limits.max_velocity + 1e-6);
    REQUIRE(std::abs(v - previous_velocity) <= limits.max_acceleration * dt + 1e-6);
    previous_position = s.commanded;
    previous_velocity = v;
  }
};

double hostile(std::mt19937_64& rng) {
  static const double kSpecial[] = {std::numeric_limits<double>::quiet_NaN(),
                                    std::numeric_limits<double>::infinity(),
                                    -std::numeric_limits<double>::infinity(),
                                    std::numeric_limits<double>::max(),
                                    -std::numeric_limits<double>::max(),
                                    std::numeric_limits<double>::denorm_min(),
                                    1e308, -1e308, 0.0, -0.0, 1.0, -1.0, 1.0000001, -1.0000001};
  std::uniform_int_distribution<int> kind(0, 4);
  switch (kind(rng)) {
    case 0:
      return kSpecial[std::uniform_int_distribution<std::size_t>(0, std::size(kSpecial) - 1)(rng)];
    case 1:
      return std::uniform_real_distribution<double>(-1e6, 1e6)(rng);
    case 2:
      return std::uniform_int_distribution<int>(0, 1)(rng) ? 1.0 : -1.0;  // bang-bang reversals
    default:
      return std::uniform_real_distribution<double>(-1.2, 1.2)(rng);
  }
}

}  // namespace

TEST_CASE("Limiter output never leaves the limits whatever the targets (seeded property test)") {
  std::mt19937_64 rng(20261213);
  for (int trial = 0; trial < 200; ++trial) {
    JointLimits limits;
    limits.lower = std::uniform_real_distribution<double>(-1.0, 0.2)(rng);
    limits.upper = limits.lower + std::uniform_real_distribution<double>(0.01, 1.8)(rng);
    limits.max_velocity = std::uniform_real_distribution<double>(0.05, 20.0)(rng);
    limits.max_acceleration = std::uniform_real_distribution<double>(0.5, 800.0)(rng);
    const double dt = trial % 2 ? 0.02 : 0.01;
    JointLimiter limiter(limits, dt, std::uniform_real_distribution<double>(-2, 2)(rng));
    Checker checker{limits, dt, limiter.position()};
    for (int tick = 0; tick < 2000; ++tick) {
      // Floods (many targets per tick) reduce to the last one; hostile values are mixed in.
      const double cap = tick % 97 < 10 ? std::uniform_real_distribution<double>(0.0, 1.0)(rng) : JointLimiter::kNoCap;
      checker.check(limiter.step(hostile(rng), cap));
    }
  }
}

TEST_CASE("Limiter reaches a reachable target and stops there") {
  JointLimiter limiter({-1, 1, 2.0, 20.0}, 0.02, 0.0);
  LimiterStep s;
  for (int i = 0; i < 200; ++i) s = limiter.step(0.8);
  CHECK(s.commanded == Approx(0.8).margin(1e-9));
  CHECK(limiter.velocity() == Approx(0.0).margin(1e-9));
  CHECK_FALSE(s.limited);
}

TEST_CASE("Limiter takes a jump no faster than the velocity limit allows") {
  JointLimiter limiter({-1, 1, 2.0, 1e6}, 0.02, -0.9);
  const LimiterStep s = limiter.step(0.9);
  CHECK(s.commanded == Approx(-0.9 + 2.0 * 0.02));
  CHECK(s.limited);
}

TEST_CASE("Limiter holds the last finite target when NaN or infinity arrives") {
  JointLimiter limiter({-1, 1, 2.0, 20.0}, 0.02, 0.0);
  for (int i = 0; i < 100; ++i) (void)limiter.step(0.5);
  const LimiterStep nan_step = limiter.step(std::numeric_limits<double>::quiet_NaN());
  CHECK(nan_step.target == Approx(0.5));
  CHECK(nan_step.commanded == Approx(0.5));
  CHECK(nan_step.limited);
  const LimiterStep inf_step = limiter.step(std::numeric_limits<double>::infinity());
  CHECK(inf_step.commanded == Approx(0.5));
}

TEST_CASE("Limiter clamps targets beyond the position limits") {
  JointLimiter limiter({-0.98, 0.98, 50.0, 1e5}, 0.02, 0.0);
  LimiterStep s;
  for (int i = 0; i < 100; ++i) s = limiter.step(5.0);
  CHECK(s.commanded == Approx(0.98));
  CHECK(s.target == Approx(0.98));
  CHECK(s.limited);
}

TEST_CASE("Limiter brakes before a position limit instead of hitting it") {
  // At full speed toward the upper limit, the acceleration bound must still hold at arrival.
  JointLimits limits{-1, 1, 5.0, 10.0};
  JointLimiter limiter(limits, 0.02, -1.0);
  Checker checker{limits, 0.02, limiter.position()};
  for (int i = 0; i < 400; ++i) checker.check(limiter.step(1.0));
  CHECK(limiter.position() == Approx(1.0));
}

TEST_CASE("Stopping point is where a hard brake ends") {
  JointLimiter limiter({-1, 1, 2.0, 10.0}, 0.02, -0.5);
  for (int i = 0; i < 10; ++i) (void)limiter.step(1.0);
  const double stop = limiter.stopping_point();
  // Brake by aiming at the stopping point: the joint must not come back.
  double last = limiter.position();
  for (int i = 0; i < 100; ++i) {
    const LimiterStep s = limiter.step(stop);
    CHECK(s.commanded >= last - 1e-12);
    last = s.commanded;
  }
  CHECK(limiter.position() == Approx(stop).margin(1e-9));
}
