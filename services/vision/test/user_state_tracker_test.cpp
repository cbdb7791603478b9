#include "nadine/vision/user_state_tracker.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace nadine;
using namespace nadine::vision;

namespace {

UserSighting seen(const std::string& id, float bearing_deg = 0, float distance = 1.0f, double frontal = 1.0) {
  UserSighting s;
  s.user_id = id;
  s.location.bearing_rad = bearing_deg * 3.14159265f / 180.0f;
  s.location.distance_m = distance;
  s.frontalness = frontal;
  return s;
}

std::vector<std::string> reasons(const std::vector<UserStateEvent>& events) {
  std::vector<std::string> out;
  for (const auto& e : events) out.push_back(e.user_id + ":" + e.reason);
  return out;
}

}  // namespace

TEST_CASE("a user enters after enter_frames sightings and leaves after leave_ms unseen") {
  UsersConfig config;
  config.enter_frames = 3;
  config.leave_after = millis(1000);
  UserStateTracker tracker(config);
  CHECK(tracker.update({seen("u-1")}, millis(0)).empty());
  CHECK(tracker.update({seen("u-1")}, millis(100)).empty());
  auto entered = tracker.update({seen("u-1")}, millis(200));
  REQUIRE(entered.size() == 1);
  CHECK(entered[0].reason == "entered");
  CHECK(entered[0].present);
  CHECK(entered[0].is_active_user);  // alone: the active user
  CHECK(entered[0].last_seen == millis(200));

  // Short absences are not "left".
  CHECK(tracker.update({}, millis(700)).empty());
  CHECK(tracker.update({seen("u-1")}, millis(900)).empty());
  CHECK(tracker.update({}, millis(1800)).empty());  // 900 ms unseen
  auto left = tracker.update({}, millis(2000));     // 1100 ms unseen
  REQUIRE(left.size() == 1);
  CHECK(left[0].reason == "left");
  CHECK(!left[0].present);
  CHECK(!left[0].is_active_user);
  CHECK(left[0].last_seen == millis(900));
  CHECK(!tracker.is_present("u-1"));

  // Coming back needs enter_frames sightings again.
  CHECK(tracker.update({seen("u-1")}, millis(3000)).empty());
  CHECK(tracker.update({seen("u-1")}, millis(3100)).empty());
  CHECK(reasons(tracker.update({seen("u-1")}, millis(3200))) == std::vector<std::string>{"u-1:entered"});
}

TEST_CASE("a flickering detection never enters") {
  UsersConfig config;
  config.enter_frames = 3;
  config.leave_after = millis(500);
  UserStateTracker tracker(config);
  for (int i = 0; i < 10; ++i) {
    // Seen once every 600 ms: each sighting starts the count again.
    CHECK(tracker.update({seen("u-9")}, millis(600) * i).empty());
  }
}

TEST_CASE("is_new is true only on the first entry of a newly enrolled user") {
  UsersConfig config;
  config.enter_frames = 1;
  config.leave_after = millis(100);
  UserStateTracker tracker(config);
  UserSighting s = seen("u-4");
  s.newly_enrolled = true;
  auto first = tracker.update({s}, 0);
  REQUIRE(first.size() == 1);
  CHECK(first[0].is_new);
  tracker.update({}, millis(500));  // left
  auto again = tracker.update({seen("u-4")}, millis(600));
  REQUIRE(again.size() == 1);
  CHECK(!again[0].is_new);
}

TEST_CASE("emotion changes, moves and names are published; small moves are not") {
  UsersConfig config;
  config.enter_frames = 1;
  config.move_deg = 10;
  UserStateTracker tracker(config);
  tracker.update({seen("u-1", 0)}, 0);
  CHECK(tracker.update({seen("u-1", 5)}, millis(100)).empty());
  CHECK(reasons(tracker.update({seen("u-1", 12)}, millis(200))) == std::vector<std::string>{"u-1:moved"});
  UserSighting happy = seen("u-1", 12);
  happy.expression.valid = true;
  happy.expression.label = Emotion::kHappiness;
  auto emotion = tracker.update({happy}, millis(300));
  REQUIRE(emotion.size() == 1);
  CHECK(emotion[0].reason == "emotion");
  CHECK(emotion[0].emotion.label == Emotion::kHappiness);
  CHECK(tracker.update({happy}, millis(400)).empty());
  UserSighting named = happy;
  named.name = "Ada";
  auto name = tracker.update({named}, millis(500));
  REQUIRE(name.size() == 1);
  CHECK(name[0].name == "Ada");
}

TEST_CASE("the active user is the speaker, else the one facing the robot, else the closest") {
  UsersConfig config;
  config.enter_frames = 1;
  UserStateTracker tracker(config);
  // u-1 left of centre and turned away, u-2 right and facing.
  const auto a = seen("u-1", 20, 0.8f, 0.2);
  const auto b = seen("u-2", -20, 1.5f, 0.95);
  tracker.update({a, b}, 0);
  CHECK(tracker.active_user() == "u-2");  // facing
  tracker.set_voice_direction(18.0f * 3.14159265f / 180.0f, millis(100));
  auto events = tracker.update({a, b}, millis(100));
  CHECK(tracker.active_user() == "u-1");  // speaking from their direction
  CHECK(reasons(events) == std::vector<std::string>{"u-2:active", "u-1:active"});
  for (const auto& e : events) CHECK(e.is_active_user == (e.user_id == "u-1"));
  // The voice is old news after voice_hold: back to facing.
  tracker.update({a, b}, millis(100) + config.voice_hold + millis(1));
  CHECK(tracker.active_user() == "u-2");

  UsersConfig closest = config;
  closest.active_policy = "closest";
  UserStateTracker by_distance(closest);
  by_distance.update({a, b}, 0);
  CHECK(by_distance.active_user() == "u-1");
}

TEST_CASE("forgetting a present user publishes a final absent state") {
  UsersConfig config;
  config.enter_frames = 1;
  UserStateTracker tracker(config);
  tracker.update({seen("u-1")}, 0);
  auto last = tracker.forget("u-1", millis(10));
  REQUIRE(last.has_value());
  CHECK(!last->present);
  CHECK(last->reason == "forgotten");
  CHECK(tracker.active_user().empty());
  CHECK(!tracker.forget("u-1", millis(20)).has_value());
}

TEST_CASE("the active user does not swap between two similar faces or through a missed frame") {
  // Seen on Megamind.avi before: two faces of similar frontalness swapped the role (and sent two
  // user_state samples) on almost every frame.
  UsersConfig config;
  config.enter_frames = 1;
  UserStateTracker tracker(config);
  tracker.update({seen("u-1", 10, 1.0f, 0.80), seen("u-2", -10, 1.0f, 0.70)}, 0);
  REQUIRE(tracker.active_user() == "u-1");
  int active_changes = 0;
  for (int i = 1; i <= 20; ++i) {
    const double wobble = i % 2 ? 0.12 : -0.05;  // u-2 sometimes a little more frontal
    std::vector<UserSighting> now_seen = {seen("u-2", -10, 1.0f, 0.80 + wobble)};
    if (i % 5 != 0) now_seen.push_back(seen("u-1", 10, 1.0f, 0.80));  // u-1's face missed every 5th frame
    for (const auto& e : tracker.update(now_seen, millis(66) * i)) active_changes += e.reason == "active" ? 1 : 0;
    CHECK(tracker.active_user() == "u-1");
  }
  CHECK(active_changes == 0);
  // A clearly better rival takes over.
  tracker.update({seen("u-1", 10, 1.0f, 0.30), seen("u-2", -10, 1.0f, 0.95)}, millis(2000));
  CHECK(tracker.active_user() == "u-2");
}
