#include "nadine/vision/face_tracker.h"

#include <catch2/catch.hpp>

using namespace nadine;
using namespace nadine::vision;

TEST_CASE("a moving face keeps its track id and two faces keep theirs") {
  FaceTracker tracker(TrackingConfig{});
  std::uint32_t a = 0, b = 0;
  for (int i = 0; i < 30; ++i) {
    const Nanos now = millis(100) * i;
    // A moves right 12 px per frame (fast for its 80 px size), B stays.
    const auto& tracks = tracker.update({BoxPx{50.0f + 12 * i, 100, 80, 80}, BoxPx{500, 120, 70, 70}}, now);
    REQUIRE(tracks.size() == 2);
    for (const auto& t : tracks) {
      if (t.box.x < 450) {
        if (a == 0) a = t.id;
        CHECK(t.id == a);
      } else {
        if (b == 0) b = t.id;
        CHECK(t.id == b);
      }
    }
  }
  CHECK(a != b);
}

TEST_CASE("a short occlusion keeps the id, a long one starts a new track") {
  TrackingConfig config;
  config.max_missed = millis(500);
  FaceTracker tracker(config);
  tracker.update({BoxPx{100, 100, 80, 80}}, 0);
  tracker.update({BoxPx{104, 100, 80, 80}}, millis(100));
  const std::uint32_t id = tracker.tracks().at(0).id;
  tracker.update({}, millis(200));
  tracker.update({}, millis(400));
  CHECK(tracker.tracks().size() == 1);  // kept through the gap
  tracker.update({BoxPx{116, 100, 80, 80}}, millis(500));
  CHECK(tracker.tracks().at(0).id == id);
  tracker.update({}, millis(600));
  tracker.update({}, millis(1200));  // 700 ms unseen > 500
  CHECK(tracker.tracks().empty());
  CHECK(tracker.dropped() == std::vector<std::uint32_t>{id});
  tracker.update({BoxPx{116, 100, 80, 80}}, millis(1300));
  CHECK(tracker.tracks().at(0).id != id);
}

TEST_CASE("a single-frame detection never becomes a confirmed track") {
  FaceTracker tracker(TrackingConfig{});
  const auto& first = tracker.update({BoxPx{10, 10, 40, 40}}, 0);
  REQUIRE(first.size() == 1);
  CHECK(!first[0].confirmed());
  CHECK(tracker.update({}, millis(100)).empty());
}

TEST_CASE("iou is the overlap over the union") {
  CHECK(iou(BoxPx{0, 0, 10, 10}, BoxPx{0, 0, 10, 10}) == Approx(1.0));
  CHECK(iou(BoxPx{0, 0, 10, 10}, BoxPx{5, 0, 10, 10}) == Approx(50.0 / 150.0));
  CHECK(iou(BoxPx{0, 0, 10, 10}, BoxPx{20, 20, 5, 5}) == 0.0f);
}
