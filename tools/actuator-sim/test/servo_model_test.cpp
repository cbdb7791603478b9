#include <catch2/catch.hpp>

#include <cmath>

#include "nadine/actuator_sim/servo_model.h"

using namespace nadine::actuator_sim;

TEST_CASE("Servo follows a step as a first-order system with its time constant") {
  ServoModel servo({0.04, 1e9, 0.0, 0.0}, 0.0);
  const double dt = 0.0001;
  for (int i = 0; i < 400; ++i) servo.step(100.0, true, dt);  // one tau
  CHECK(servo.position() == Approx(100.0 * (1.0 - std::exp(-1.0))).epsilon(0.01));
}

TEST_CASE("Servo speed is capped at its maximum rate") {
  ServoModel servo({0.04, 100.0, 0.0, 0.0}, 0.0);
  for (int i = 0; i < 200; ++i) servo.step(1000.0, true, 0.005);  // 1 s
  CHECK(servo.position() == Approx(100.0));
}

TEST_CASE("Servo waits out its transport delay and ignores errors inside the dead band") {
  ServoModel delayed({0.04, 1e9, 0.0, 0.02}, 0.0);
  for (int i = 0; i < 4; ++i) delayed.step(100.0, true, 0.005);  // 20 ms: nothing has arrived yet
  CHECK(delayed.position() == 0.0);
  delayed.step(100.0, true, 0.005);
  CHECK(delayed.position() > 0.0);

  ServoModel dead({0.04, 1e9, 2.0, 0.0}, 0.0);
  dead.step(1.5, true, 0.005);
  CHECK(dead.position() == 0.0);
}

TEST_CASE("An unpowered servo does not move") {
  ServoModel servo({0.04, 1e9, 0.0, 0.0}, 10.0);
  for (int i = 0; i < 100; ++i) servo.step(100.0, false, 0.005);
  CHECK(servo.position() == 10.0);
}
