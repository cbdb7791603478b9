// AffectService: what the DDS adapter relies on, driven by a ManualClock.
#include "nadine/affect/affect_service.h"

#include "affect_test_util.h"
#include "nadine/common/clock.h"

using namespace nadine::affect;
using nadine::ManualClock;

namespace {

AffectConfig host_config() {
  AffectConfig config;
  config.personality = nadine::affect::test::example_host();
  return config;
}

}  // namespace

TEST_CASE("The service publishes its first state at once, then nothing until a change or the period") {
  ManualClock clock(nadine::millis(123456));  // engine time starts at the clock's start
  AffectService service(host_config(), clock);
  const auto first = service.poll();
  REQUIRE(first);
  CHECK(first->t_ms == 0);
  CHECK(first->mood_display == "moderate Exuberant");
  CHECK_FALSE(service.poll());
  clock.advance_ms(499);
  CHECK_FALSE(service.poll());
  clock.advance_ms(1);  // a tick at the default mood changes nothing, but the 2 Hz period is due
  const auto periodic = service.poll();
  REQUIRE(periodic);
  CHECK(periodic->t_ms == 500);
  CHECK(periodic->mood == first->mood);
}

TEST_CASE("An appraisal is published at once, and its ticks move the mood as in Example 2") {
  ManualClock clock;
  AffectService service(host_config(), clock);
  REQUIRE(service.poll());
  const auto stored = service.on_appraisal({"anger", 0.8, "u1"});
  REQUIRE(stored);
  CHECK(*stored == Approx(0.867582).margin(1e-6));
  const auto changed = service.poll();
  REQUIRE(changed);
  CHECK(changed->emotion == EmotionLabel::kAnger);
  CHECK(changed->emotion_cause == "u1");
  CHECK(changed->last_appraisal.cause == "u1");
  clock.advance_ms(500);
  const auto ticked = service.poll();
  REQUIRE(ticked);
  nadine::affect::test::check_pad(ticked->mood, {0.153901, 0.508244, 0.153468});
}

TEST_CASE("next_wakeup names the next tick or periodic publish on the clock's time line") {
  ManualClock clock(nadine::millis(1000));
  AffectService service(host_config(), clock);
  REQUIRE(service.poll());
  CHECK(service.next_wakeup() == nadine::millis(1500));
  clock.advance_ms(500);
  REQUIRE(service.poll());
  CHECK(service.next_wakeup() == nadine::millis(2000));
}

TEST_CASE("Bad appraisals are rejected and counted") {
  ManualClock clock;
  AffectService service(host_config(), clock);
  const auto bad = service.on_appraisal({"joy", 0.5, ""});
  REQUIRE_FALSE(bad);
  CHECK(service.events_rejected() == 1);
  CHECK(service.engine().entries().empty());
}

TEST_CASE("Contagion is off by default") {
  ManualClock clock;
  AffectService service(host_config(), clock);
  const auto fed = service.on_user_emotion({"user-1", "sadness", 0.9});
  REQUIRE(fed);
  CHECK_FALSE(*fed);
  CHECK(service.engine().entries().empty());
}

TEST_CASE("With contagion on, a confident perceived emotion becomes a weak event, rate limited") {
  AffectConfig config = host_config();
  config.contagion.enabled = true;
  config.model.modulation = ModulationMode::kNone;
  ManualClock clock;
  AffectService service(config, clock);
  CHECK_FALSE(*service.on_user_emotion({"user-1", "sadness", 0.4}));  // below min_confidence
  CHECK_FALSE(*service.on_user_emotion({"user-1", "neutral", 1.0}));
  REQUIRE(*service.on_user_emotion({"user-1", "sadness", 0.9}));
  REQUIRE(service.engine().entries().size() == 1);
  CHECK(service.engine().entries()[0].initial == Approx(0.3 * 0.9));
  CHECK(service.engine().entries()[0].cause == "user-1");
  clock.advance_ms(4999);
  CHECK_FALSE(*service.on_user_emotion({"user-1", "happiness", 0.9}));  // within min_interval_ms
  clock.advance_ms(1);
  CHECK(*service.on_user_emotion({"user-1", "happiness", 0.9}));
  CHECK_FALSE(service.on_user_emotion({"user-1", "smug", 0.9}));
}
