#include "nadine/vision/vision_pipeline.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <map>
#include <set>

#include "nadine/vision/face_gallery.h"
#include "test_images.h"

using namespace nadine;
using namespace nadine::vision;
using namespace nadine::vision::test;

namespace {

// Two people on a 640x480 stage: the astronaut's head (from astronaut.png) and Tom Cruise's
// (from dlib's examples, scaled so the face is ~110 px), each pasted where the scene puts them.
struct Stage {
  cv::Mat astronaut_patch;
  cv::Mat tom_patch;

  Stage() {
    const cv::Mat astronaut = load_image(kAstronaut);
    astronaut_patch = astronaut(cv::Rect(128, 20, 190, 210)).clone();  // face at about (50, 50) in the patch
    const cv::Mat tom = load_image(kDlibFaces + "Tom_Cruise_avp_2014_4.jpg");
    cv::Mat head = tom(cv::Rect(0, 120, 565, 620)).clone();
    cv::resize(head, tom_patch, cv::Size(), 0.24, 0.24, cv::INTER_AREA);  // face ~110 px
  }

  // astronaut_x < 0 or tom_y < 0: that person is not in the frame.
  cv::Mat frame(int astronaut_x, int tom_y) const {
    cv::Mat canvas(480, 640, CV_8UC3, cv::Scalar(120, 125, 130));
    if (astronaut_x >= 0) astronaut_patch.copyTo(canvas(cv::Rect(astronaut_x, 150, astronaut_patch.cols, astronaut_patch.rows)));
    if (tom_y >= 0) tom_patch.copyTo(canvas(cv::Rect(440, tom_y, tom_patch.cols, tom_patch.rows)));
    return canvas;
  }
};

VisionConfig pipeline_config(const std::string& dir) {
  VisionConfig c = test_config(dir);
  c.users.enter_frames = 3;
  c.users.leave_after = millis(1500);
  c.people.person_hz = 1;
  return c;
}

struct Run {
  std::map<std::string, std::set<std::uint32_t>> tracks_by_side;  // "left"/"right" -> track ids seen
  std::map<std::uint32_t, std::set<std::string>> users_by_track;
  std::vector<UserStateEvent> events;
  std::vector<FaceObservation> last_faces;
};

void play(VisionPipeline& pipeline, const Stage& stage, ManualClock& clock, int frames, int astronaut_x0,
          int astronaut_dx, int tom_y0, int tom_dy, Run& run, const std::set<int>& astronaut_hidden = {}) {
  for (int i = 0; i < frames; ++i) {
    const int ax = astronaut_x0 < 0 || astronaut_hidden.count(i) ? -1 : astronaut_x0 + astronaut_dx * i;
    const int ty = tom_y0 < 0 ? -1 : tom_y0 + tom_dy * i;
    const VisionOutput out = pipeline.process(stage.frame(ax, ty), clock.now());
    for (const auto& f : out.faces) {
      run.tracks_by_side[f.bbox.cx() < 400 ? "left" : "right"].insert(f.track_id);
      if (!f.user_id.empty()) run.users_by_track[f.track_id].insert(f.user_id);
    }
    run.events.insert(run.events.end(), out.user_events.begin(), out.user_events.end());
    run.last_faces = out.faces;
    clock.advance_ms(100);
  }
}

std::vector<UserStateEvent> events_of(const Run& run, const std::string& reason) {
  std::vector<UserStateEvent> out;
  for (const auto& e : run.events) {
    if (e.reason == reason) out.push_back(e);
  }
  return out;
}

}  // namespace

TEST_CASE("two people are tracked, enrolled once each, leave, and are recognised when they return") {
  const std::string dir = fresh_dir("pipeline");
  auto created = VisionPipeline::create(pipeline_config(dir));
  REQUIRE(created.ok());
  VisionPipeline& pipeline = **created;
  const Stage stage;
  ManualClock clock(millis(10'000));

  // 3 s: the astronaut walks right (4 px per frame) and is hidden for 3 frames; Tom moves down.
  Run first;
  play(pipeline, stage, clock, 30, 20, 4, 60, 2, first, {14, 15, 16});
  INFO("tracks left " << first.tracks_by_side["left"].size() << " right " << first.tracks_by_side["right"].size());
  CHECK(first.tracks_by_side["left"].size() == 1);   // stable through motion and the occlusion
  CHECK(first.tracks_by_side["right"].size() == 1);
  CHECK(pipeline.gallery().users().size() == 2);
  for (const auto& [track, users] : first.users_by_track) CHECK(users.size() == 1);  // never switched

  auto entered = events_of(first, "entered");
  REQUIRE(entered.size() == 2);
  std::set<std::string> ids;
  for (const auto& e : entered) {
    CHECK(e.is_new);
    CHECK(e.present);
    ids.insert(e.user_id);
  }
  CHECK(ids == std::set<std::string>{"u-1", "u-2"});
  // The astronaut is left of centre (positive bearing), Tom right (negative).
  std::string astronaut_id, tom_id;
  for (const auto& f : first.last_faces) {
    if (f.bbox.cx() < 320) {
      astronaut_id = f.user_id;
      CHECK(f.location.bearing_rad > 0);
    } else {
      tom_id = f.user_id;
      CHECK(f.location.bearing_rad < 0);
    }
    CHECK(f.location.distance_m > 0.3f);
    CHECK(f.location.distance_m < 3.0f);
    CHECK(f.expression.valid);
  }
  REQUIRE(!astronaut_id.empty());
  REQUIRE(!tom_id.empty());
  CHECK(astronaut_id != tom_id);
  // The smiling astronaut reads as happy against the dataset baseline before their own is known.
  for (const auto& f : first.last_faces) {
    if (f.user_id == astronaut_id) CHECK(f.expression.label == Emotion::kHappiness);
  }

  // Both leave for 2 s: two "left" states.
  Run away;
  play(pipeline, stage, clock, 20, -1, 0, -1, 0, away);
  auto left = events_of(away, "left");
  CHECK(left.size() == 2);
  for (const auto& e : left) CHECK(!e.present);

  // They come back at other places: the same ids, no new enrolment, not new.
  Run back;
  play(pipeline, stage, clock, 15, 300, -3, 200, -2, back);
  CHECK(pipeline.gallery().users().size() == 2);
  auto returned = events_of(back, "entered");
  REQUIRE(returned.size() == 2);
  std::set<std::string> back_ids;
  for (const auto& e : returned) {
    CHECK(!e.is_new);
    back_ids.insert(e.user_id);
  }
  CHECK(back_ids == ids);
  for (const auto& [track, users] : back.users_by_track) {
    CHECK(first.users_by_track.count(track) == 0);  // new tracks...
    CHECK(users.size() == 1);                        // ...with one identity each
  }

  // Forget the astronaut: a final absent state, gallery entry gone, and not re-enrolled while in view.
  auto forgotten = pipeline.forget(astronaut_id, clock.now());
  REQUIRE(forgotten.ok());
  REQUIRE(forgotten->size() == 1);
  CHECK(!(*forgotten)[0].present);
  CHECK(!pipeline.gallery().has_user(astronaut_id));
  Run after;
  play(pipeline, stage, clock, 15, 255, 0, 170, 0, after);
  CHECK(pipeline.gallery().users() == std::vector<std::string>{tom_id});
  CHECK(!pipeline.forget("u-77", clock.now()).ok());
}

TEST_CASE("the gallery survives a restart: a known face is recognised by a new pipeline") {
  const std::string dir = fresh_dir("pipeline_restart");
  const Stage stage;
  std::string id;
  {
    auto pipeline = VisionPipeline::create(pipeline_config(dir));
    REQUIRE(pipeline.ok());
    ManualClock clock;
    Run run;
    play(**pipeline, stage, clock, 20, 100, 0, -1, 0, run);
    REQUIRE((*pipeline)->gallery().users().size() == 1);
    id = (*pipeline)->gallery().users()[0];
    REQUIRE((*pipeline)->set_name(id, "Astronaut").ok());
  }
  auto restarted = VisionPipeline::create(pipeline_config(dir));
  REQUIRE(restarted.ok());
  ManualClock clock;
  Run run;
  play(**restarted, stage, clock, 8, 150, 0, -1, 0, run);
  auto entered = events_of(run, "entered");
  REQUIRE(entered.size() == 1);
  CHECK(entered[0].user_id == id);
  CHECK(entered[0].name == "Astronaut");
  CHECK(!entered[0].is_new);
  CHECK((*restarted)->gallery().users().size() == 1);
}

TEST_CASE("heavy stages run at their own lower rates") {
  VisionConfig config = pipeline_config("");
  config.identity.identify_hz = 5;
  config.expression.expression_hz = 2;
  config.people.person_hz = 1;
  auto pipeline = VisionPipeline::create(config);
  REQUIRE(pipeline.ok());
  const Stage stage;
  ManualClock clock;
  int identity = 0, expression = 0, people = 0;
  for (int i = 0; i < 20; ++i) {  // 2 s at 10 fps, one face
    const VisionOutput out = (*pipeline)->process(stage.frame(100, -1), clock.now());
    identity += out.times.identity_runs;
    expression += out.times.expression_runs;
    people += out.times.people_ran ? 1 : 0;
    clock.advance_ms(100);
  }
  // The track is confirmed on frame 2; from there 19 frames = 1.9 s.
  CHECK(identity == 10);
  CHECK(expression == 4);
  CHECK(people == 2);
}

TEST_CASE("video frame payloads decode, bad ones are errors") {
  cv::Mat image(4, 6, CV_8UC3, cv::Scalar(1, 2, 3));
  auto bgr = decode_video_frame("bgr8", 6, 4, image.data, image.total() * 3);
  REQUIRE(bgr.ok());
  CHECK(bgr->at<cv::Vec3b>(0, 0) == cv::Vec3b(1, 2, 3));
  cv::Mat gray(4, 6, CV_8UC1, cv::Scalar(9));
  auto g = decode_video_frame("gray8", 6, 4, gray.data, gray.total());
  REQUIRE(g.ok());
  CHECK(g->channels() == 3);
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", image, jpeg);
  CHECK(decode_video_frame("jpeg", 6, 4, jpeg.data(), jpeg.size()).ok());
  CHECK(!decode_video_frame("jpeg", 7, 4, jpeg.data(), jpeg.size()).ok());
  CHECK(!decode_video_frame("bgr8", 6, 4, image.data, 10).ok());
  CHECK(!decode_video_frame("png", 6, 4, image.data, image.total() * 3).ok());
  CHECK(!decode_video_frame("bgr8", 0, 4, image.data, 0).ok());
}

TEST_CASE("the vision config is read with range checks and rejects unknown keys") {
  auto node = ConfigNode::parse(
      "vision:\n  detection:\n    detector: lbp\n  identity:\n    identify_hz: 4\n  users:\n    leave_ms: 2500\n");
  const VisionConfig c = read_vision_config(node.child("vision"));
  CHECK(c.detection.detector == "lbp");
  CHECK(c.identity.identify_hz == 4);
  CHECK(c.users.leave_after == millis(2500));
  auto bad = ConfigNode::parse("vision:\n  identity:\n    votes_to_know: 9\n    vote_window: 5\n");
  CHECK_THROWS_AS(read_vision_config(bad.child("vision")), ConfigError);
  CHECK(c.detection.verify == "dlib_hog");  // the default
  auto no_verify = ConfigNode::parse("vision:\n  detection:\n    verify: none\n");
  CHECK(read_vision_config(no_verify.child("vision")).detection.verify == "none");
  auto bad_verify = ConfigNode::parse("vision:\n  detection:\n    verify: eyes\n");
  CHECK_THROWS_AS(read_vision_config(bad_verify.child("vision")), ConfigError);
  auto unknown = ConfigNode::parse("vision:\n  tracking:\n    iou: 0.3\n");
  CHECK_THROWS_AS(read_vision_config(unknown.child("vision")), ConfigError);
  auto sface = ConfigNode::parse("vision:\n  identity:\n    recognizer: sface\n    sface_model: /x.onnx\n");
  CHECK_THROWS_AS(read_vision_config(sface.child("vision")), ConfigError);  // needs YuNet too
  // The shipped config.yaml reads cleanly.
  auto shipped = ConfigNode::load_file(std::string(NADINE_SOURCE_DIR) + "/services/vision/config.yaml", false);
  CHECK_NOTHROW(read_vision_config(shipped.child("vision")));
}

TEST_CASE("face-free Debian images held in front of the camera give no face and enrol nobody") {
  // The cascade alone finds faces in several of them (folds, fur, windows); the HOG check stops
  // every one before it becomes a track. With detection.verify none this test fails.
  auto pipeline = VisionPipeline::create(pipeline_config(""));
  REQUIRE(pipeline.ok());
  ManualClock clock;
  int detections = 0;
  for (const std::string& path : face_free_images()) {
    cv::Mat frame;
    cv::resize(load_image(path), frame, cv::Size(640, 480), 0, 0, cv::INTER_AREA);
    for (int i = 0; i < 15; ++i) {  // 1.5 s still: long enough to confirm and to enrol
      const VisionOutput out = (*pipeline)->process(frame, clock.now());
      detections += static_cast<int>(out.detections.size());
      INFO(path << " frame " << i);
      CHECK(out.faces.empty());
      clock.advance_ms(100);
    }
    clock.advance_ms(2000);  // the next picture after a pause
  }
  CHECK(detections > 0);  // the cascade did fire: the check, not luck, kept them out
  CHECK((*pipeline)->tracks_confirmed() == 0);
  CHECK((*pipeline)->gallery().users().empty());
}

TEST_CASE("Megamind.avi's opening shot: two faces give two tracks and at most two users") {
  // Frames 0-95 of opencv-doc's Megamind.avi (720x528, 24 fps): Roxanne in front, a man at a
  // table behind her, nobody else. The unverified cascade made 6 confirmed tracks and 4 users here.
  const std::string path = require_path(kOpencvData + "Megamind.avi");
  cv::VideoCapture video(path);
  REQUIRE(video.isOpened());
  auto pipeline = VisionPipeline::create(pipeline_config(""));
  REQUIRE(pipeline.ok());
  ManualClock clock;
  std::set<std::uint32_t> tracks;
  std::map<std::uint32_t, std::set<std::string>> users_by_track;
  cv::Mat frame;
  int frames = 0;
  while (frames < 96 && video.read(frame)) {
    const VisionOutput out = (*pipeline)->process(frame, clock.now());
    for (const auto& f : out.faces) {
      tracks.insert(f.track_id);
      if (!f.user_id.empty()) users_by_track[f.track_id].insert(f.user_id);
    }
    clock.advance_ms(42);
    ++frames;
  }
  REQUIRE(frames == 96);
  CHECK(tracks.size() == 2);
  CHECK((*pipeline)->gallery().users().size() <= 2);
  for (const auto& [track, users] : users_by_track) CHECK(users.size() == 1);  // one identity per face
}
