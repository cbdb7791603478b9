// Issue 7's "done when", as a test: a video file of two people (A, nobody, B, nobody, A again;
// built from Debian's images by people_video.h) plays through sensor-gateway's file source into
// sensor/video_frame; the vision adapter over DDS reports on perception/user_state each person
// enrolled once, B under another id, A re-recognised under A's id on return, with a bearing in the
// camera's field of view and an expression label.
#include <catch2/catch.hpp>

#include <filesystem>
#include <set>

#include "nadine/dds/endpoint.h"
#include "nadine/dds/test_participants.h"
#include "nadine/dds/topics.h"
#include "nadine/video/video_source.h"
#include "nadine/vision/vision_adapter.h"
#include "people_video.h"

using namespace nadine;
using namespace std::chrono_literals;
namespace ndds = nadine::dds;

namespace {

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

struct Sighting {
  int frame;
  nadine::UserState state;
};

}  // namespace

TEST_CASE("a video of A, B and A again over DDS: each enrolled once, A re-recognised on return") {
  const auto video_path = std::filesystem::temp_directory_path() / "nadine_people_video.avi";
  auto written = vision::test::write_people_video(video_path.string());
  if (!written) FAIL(written.error().describe());

  auto sensor = ndds::testing::participant("a");
  auto vision_side = ndds::testing::participant("b");
  vision::VisionConfig config;  // the service defaults, gallery in memory
  config.identity.gallery_dir = "";
  ManualClock clock(millis(1000));
  auto adapter = vision::VisionAdapter::create(vision_side, config, clock);
  REQUIRE(adapter.ok());

  auto frames_pub = ndds::Publisher<nadine::VideoFrame>::create(sensor, ndds::topics::kVideoFrame);
  REQUIRE(frames_pub.ok());
  auto states = ndds::Subscriber<nadine::UserState>::create(sensor, ndds::topics::kUserState);
  REQUIRE(states.ok());
  REQUIRE((*frames_pub)->wait_for_matched(1, 10s));
  REQUIRE((*states)->wait_for_matched(1, 10s));

  // sensor-gateway's file source, paced at the file's 15 fps on the manual clock.
  video::VideoFeedConfig feed_config;
  feed_config.source = "file";
  feed_config.path = video_path.string();
  feed_config.encoding = video::FrameEncoding::kJpeg;
  video::VideoFeed feed(feed_config, video::make_file_source(video_path), clock);

  std::vector<Sighting> seen;
  int played = 0;
  while (true) {
    auto polled = feed.poll();
    REQUIRE(polled.ok());
    if (polled->ended) break;
    if (!polled->frame) {
      clock.set(feed.next_due());
      continue;
    }
    const nadine::VideoFrame sample = to_dds(*polled->frame);
    // sensor/video_frame is best effort: resend until the adapter has taken this frame.
    const std::uint64_t before = (*adapter)->frames_processed();
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while ((*adapter)->frames_processed() == before) {
      REQUIRE(std::chrono::steady_clock::now() < deadline);
      (*frames_pub)->write(sample);
      for (int spin = 0; spin < 200 && !(*adapter)->tick(); ++spin) std::this_thread::yield();
    }
    for (auto& s : (*states)->take_all()) seen.push_back({played, s});
    ++played;
  }
  CHECK(played == 270);
  // The last states (A leaving is not in the video: it ends with A present) arrive reliably.
  for (auto more = (*states)->wait_next(500ms); more; more = (*states)->wait_next(200ms)) seen.push_back({played, *more});

  // Arrivals in order: the first present state of each appearance.
  std::vector<Sighting> arrivals;
  std::set<std::string> present;
  const std::set<std::string> labels = {"happiness", "sadness", "anger", "fear", "disgust", "surprise", "neutral"};
  for (const auto& s : seen) {
    const std::string id(s.state.user_id());
    INFO("frame " << s.frame << " " << id << " present " << s.state.present());
    if (s.state.present()) {
      CHECK(std::abs(s.state.location().bearing_deg()) < 30.0f);  // inside the 60 degree field of view
      CHECK(labels.count(std::string(s.state.emotion())) == 1);
      if (!present.count(id)) arrivals.push_back(s);
      present.insert(id);
    } else {
      present.erase(id);
    }
  }
  REQUIRE(arrivals.size() == 3);
  const std::string a_id(arrivals[0].state.user_id()), b_id(arrivals[1].state.user_id());
  // A during frames 0-59, B during 105-164, A again from 210.
  CHECK(arrivals[0].frame < 60);
  CHECK(arrivals[0].state.is_new());
  CHECK(arrivals[0].state.location().bearing_deg() > 0.0f);  // A stands left of the image centre
  CHECK(arrivals[1].frame >= 105);
  CHECK(arrivals[1].frame < 165);
  CHECK(b_id != a_id);
  CHECK(arrivals[1].state.is_new());
  CHECK(arrivals[1].state.location().bearing_deg() < 0.0f);  // B right of it
  CHECK(arrivals[2].frame >= 210);
  CHECK(std::string(arrivals[2].state.user_id()) == a_id);   // re-recognised, not enrolled again
  CHECK(!arrivals[2].state.is_new());
  // Both left during the empty scenes before the next person came.
  int left = 0;
  for (const auto& s : seen) left += s.state.present() ? 0 : 1;
  CHECK(left >= 2);
  std::filesystem::remove(video_path);
}
