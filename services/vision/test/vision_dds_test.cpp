// End to end over DDS: an image-folder source (sensor-gateway's VideoFeed) publishes
// sensor/video_frame, the vision adapter turns it into perception/faces and perception/user_state,
// and a memory/event "forget" removes the user again.
#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>

#include "nadine/dds/endpoint.h"
#include "nadine/dds/test_participants.h"
#include "nadine/dds/topics.h"
#include "nadine/video/video_source.h"
#include "nadine/vision/vision_adapter.h"

using namespace nadine;
using namespace std::chrono_literals;
namespace ndds = nadine::dds;

namespace {

const char* kAstronaut = "/usr/lib/python3/dist-packages/skimage/data/astronaut.png";  // python3-skimage

// 40 frames of the astronaut's head drifting across a 640x480 frame, written as JPEG files.
std::filesystem::path write_scene() {
  if (!std::filesystem::exists(kAstronaut)) FAIL(std::string(kAstronaut) + " is missing: install python3-skimage");
  const cv::Mat astronaut = cv::imread(kAstronaut);
  const cv::Mat patch = astronaut(cv::Rect(128, 20, 190, 210)).clone();
  const auto dir = std::filesystem::temp_directory_path() / "nadine_vision_dds_scene";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (int i = 0; i < 40; ++i) {
    cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(120, 125, 130));
    patch.copyTo(frame(cv::Rect(60 + 3 * i, 140, patch.cols, patch.rows)));
    char name[32];
    std::snprintf(name, sizeof name, "frame_%03d.jpg", i);
    cv::imwrite((dir / name).string(), frame, {cv::IMWRITE_JPEG_QUALITY, 90});
  }
  return dir;
}

nadine::VideoFrame to_dds(const video::VideoFrame& f) {
  nadine::VideoFrame out;
  out.camera_id(f.camera_id);
  out.seq(static_cast<std::uint32_t>(f.seq));
  out.stamp(f.stamp);
  out.width(static_cast<std::uint32_t>(f.width));
  out.height(static_cast<std::uint32_t>(f.height));
  out.encoding(video::to_string(f.encoding));
  out.data(f.data);
  return out;
}

}  // namespace

TEST_CASE("a file source played over DDS enrols the user once on perception/user_state, and forget removes them") {
  const auto scene = write_scene();
  auto sensor = ndds::testing::participant("a");
  auto vision_side = ndds::testing::participant("b");

  vision::VisionConfig config;
  config.identity.gallery_dir = "";
  config.users.enter_frames = 3;
  ManualClock clock(millis(1000));
  auto adapter = vision::VisionAdapter::create(vision_side, config, clock);
  REQUIRE(adapter.ok());

  auto frames_pub = ndds::Publisher<nadine::VideoFrame>::create(sensor, ndds::topics::kVideoFrame);
  REQUIRE(frames_pub.ok());
  auto memory_pub = ndds::Publisher<nadine::MemoryEvent>::create(sensor, ndds::topics::kMemoryEvent);
  REQUIRE(memory_pub.ok());
  auto states = ndds::Subscriber<nadine::UserState>::create(sensor, ndds::topics::kUserState);
  REQUIRE(states.ok());
  auto faces = ndds::Subscriber<nadine::FaceArray>::create(sensor, ndds::topics::kFaces);
  REQUIRE(faces.ok());
  REQUIRE((*frames_pub)->wait_for_matched(1, 10s));
  REQUIRE((*states)->wait_for_matched(1, 10s));

  video::VideoFeedConfig feed_config;
  feed_config.source = "folder";
  feed_config.path = scene.string();
  feed_config.fps = 10;
  feed_config.encoding = video::FrameEncoding::kJpeg;
  video::VideoFeed feed(feed_config, video::make_folder_source(scene), clock);

  int played = 0;
  for (;;) {
    auto polled = feed.poll();
    REQUIRE(polled.ok());
    if (polled->ended) break;
    REQUIRE(polled->frame.has_value());
    const nadine::VideoFrame sample = to_dds(*polled->frame);
    // sensor/video_frame is best effort: resend until the adapter has taken this frame.
    const std::uint64_t before = (*adapter)->frames_processed();
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while ((*adapter)->frames_processed() == before) {
      REQUIRE(std::chrono::steady_clock::now() < deadline);
      (*frames_pub)->write(sample);
      for (int spin = 0; spin < 200 && !(*adapter)->tick(); ++spin) std::this_thread::yield();
    }
    ++played;
    clock.advance_ms(100);
  }
  CHECK(played == 40);

  auto entered = (*states)->wait_for([](const nadine::UserState& s) { return s.present(); }, 10s);
  REQUIRE(entered.has_value());
  const std::string user_id = std::string(entered->user_id());
  CHECK(user_id == "u-1");
  CHECK(entered->is_new());
  CHECK(entered->is_active_user());
  CHECK(entered->location().bearing_deg() > 0.0f);  // left of the image centre
  CHECK(entered->location().distance_m() > 0.3f);
  CHECK(std::string(entered->emotion()) == "happiness");

  auto with_face = (*faces)->wait_for([&](const nadine::FaceArray& f) {
    return f.faces().size() == 1 && std::string(f.faces()[0].user_id()) == user_id;
  }, 10s);
  REQUIRE(with_face.has_value());
  CHECK(with_face->faces()[0].expression().scores().size() == 7);

  // Nobody else was enrolled: every present state is the same user.
  for (auto more = (*states)->wait_next(200ms); more; more = (*states)->wait_next(200ms)) {
    CHECK(std::string(more->user_id()) == user_id);
  }

  nadine::MemoryEvent forget;
  forget.user_id(user_id);
  forget.kind("forget");
  REQUIRE((*memory_pub)->wait_for_matched(1, 10s));
  (*memory_pub)->write(forget);
  std::optional<nadine::UserState> gone;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!gone && std::chrono::steady_clock::now() < deadline) {
    (*adapter)->tick();
    gone = (*states)->wait_for([&](const nadine::UserState& s) { return !s.present() && std::string(s.user_id()) == user_id; }, 50ms);
  }
  REQUIRE(gone.has_value());
}
