// The rate `nadine spy hz` and `nadine spy list` print, on a ManualClock: a start-up burst (the
// kept history a new subscription gets at once) is not counted, and the rate is the topic's.
#include "nadine/spy/rate_meter.h"

#include <catch2/catch.hpp>

using nadine::ManualClock;
using nadine::millis;
using nadine::spy::format_rate;
using nadine::spy::RateMeter;

TEST_CASE("a start-up burst is not counted: 10 Hz after a burst of 50 reads 10.00 Hz") {
  ManualClock clock(millis(100'000));
  RateMeter meter(clock);
  CHECK(format_rate(meter.read()) == "no samples");
  for (int i = 0; i < 50; ++i) meter.on_sample();  // history delivered on match
  CHECK(meter.read().warming_up);
  CHECK(format_rate(meter.read()) == "warming up");
  for (int i = 0; i < 80; ++i) {  // 8 s at 10 Hz
    clock.advance_ms(100);
    meter.on_sample();
  }
  const auto r = meter.read();
  CHECK_FALSE(r.warming_up);
  REQUIRE(r.hz.has_value());
  CHECK(*r.hz == Approx(10.0).epsilon(1e-9));
  CHECK(format_rate(r) == "10.00 Hz");
  CHECK(r.not_counted == 50 + 9);  // the burst and the rest of its first second
  CHECK(r.samples == 50);          // the last 5 s
  CHECK(r.min_interval_s == Approx(0.1));
  CHECK(r.max_interval_s == Approx(0.1));
  CHECK(r.stddev_interval_s == Approx(0.0).margin(1e-9));
}

TEST_CASE("the rate follows the window: jitter, a slower writer, and a writer that stopped") {
  ManualClock clock;
  RateMeter meter(clock, {nadine::kNanosPerSecond, 4 * nadine::kNanosPerSecond});
  meter.on_sample();
  clock.advance_ms(1000);
  // Intervals of 90 and 110 ms: 10 Hz on average.
  for (int i = 0; i < 40; ++i) {
    clock.advance_ms(i % 2 ? 90 : 110);
    meter.on_sample();
  }
  auto r = meter.read();
  REQUIRE(r.hz.has_value());
  CHECK(*r.hz == Approx(10.0).epsilon(0.01));
  CHECK(r.min_interval_s == Approx(0.09));
  CHECK(r.max_interval_s == Approx(0.11));
  CHECK(r.stddev_interval_s == Approx(0.01).epsilon(0.01));
  // The writer slows to 2 Hz: once the window holds only those, the reading says 2 Hz.
  for (int i = 0; i < 20; ++i) {
    clock.advance_ms(500);
    meter.on_sample();
  }
  r = meter.read();
  REQUIRE(r.hz.has_value());
  CHECK(*r.hz == Approx(2.0).epsilon(1e-9));
  // It stops: one sample left in the window, then none.
  clock.advance_ms(3600);
  CHECK(meter.read().samples == 1);
  CHECK(format_rate(meter.read()) == "< 0.25 Hz");
  clock.advance_ms(1000);
  CHECK(meter.read().samples == 0);
  CHECK(format_rate(meter.read()) == "0 Hz");
}

TEST_CASE("samples delivered in one batch have no rate of their own") {
  ManualClock clock;
  RateMeter meter(clock);
  meter.on_sample();
  clock.advance_ms(1500);
  for (int i = 0; i < 5; ++i) meter.on_sample();
  const auto r = meter.read();
  CHECK(r.samples == 5);
  CHECK_FALSE(r.hz.has_value());
}
