#include <catch2/catch.hpp>

#include "nadine/common/clock.h"

TEST_CASE("a manual clock moves only when advanced") {
  nadine::ManualClock clock(100);
  CHECK(clock.now() == 100);
  clock.advance_ms(5);
  CHECK(clock.now() == 100 + 5'000'000);
  clock.set(7);
  CHECK(clock.now() == 7);
}

TEST_CASE("the system clock is monotonic") {
  const nadine::Nanos a = nadine::SystemClock::instance().now();
  const nadine::Nanos b = nadine::SystemClock::instance().now();
  CHECK(b >= a);
}
