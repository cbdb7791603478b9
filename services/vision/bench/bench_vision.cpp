// nadine-bench-vision: frames per second and latency per stage of the vision pipeline at 640x480
// on one core. Input: a scene built from Debian's sample faces (astronaut.png, Tom Cruise from dlib's
// examples) moving across a 640x480 frame, or any video file (--video, scaled to 640x480).
//
//   nadine-bench-vision [--frames N] [--video PATH] [--detector haar|lbp|dlib_hog] [--json]
//
// Pass 1 runs every stage on every frame to measure each stage's cost; pass 2 runs the service
// configuration (config.yaml rates) to measure what the service sustains.
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "nadine/common/clock.h"
#include "nadine/video/video_source.h"
#include "nadine/vision/vision_config.h"
#include "nadine/vision/vision_pipeline.h"

using namespace nadine;
using namespace nadine::vision;

namespace {

struct Series {
  std::vector<double> values;
  void add(double v) { values.push_back(v); }
  double mean() const {
    if (values.empty()) return 0;
    double s = 0;
    for (double v : values) s += v;
    return s / static_cast<double>(values.size());
  }
  double percentile(double p) const {
    if (values.empty()) return 0;
    std::vector<double> v = values;
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
  }
};

std::vector<cv::Mat> scene_frames(int count) {
  const char* astronaut_path = "/usr/lib/python3/dist-packages/skimage/data/astronaut.png";
  const char* tom_path = "/usr/share/doc/libdlib19.1/examples/faces/Tom_Cruise_avp_2014_4.jpg";
  cv::Mat astronaut = cv::imread(astronaut_path), tom = cv::imread(tom_path);
  if (astronaut.empty() || tom.empty()) {
    std::fprintf(stderr, "missing %s (python3-skimage) or %s (libdlib19.1)\n", astronaut_path, tom_path);
    std::exit(2);
  }
  const cv::Mat a_patch = astronaut(cv::Rect(128, 20, 190, 210)).clone();
  cv::Mat t_patch;
  cv::resize(tom(cv::Rect(0, 120, 565, 620)), t_patch, cv::Size(), 0.24, 0.24, cv::INTER_AREA);
  // A real-looking background: a Debian sample photo, not a flat colour.
  cv::Mat background = cv::imread("/usr/share/doc/opencv-doc/examples/data/building.jpg");
  if (background.empty()) background = cv::Mat(480, 640, CV_8UC3, cv::Scalar(120, 125, 130));
  cv::resize(background, background, cv::Size(640, 480));
  std::vector<cv::Mat> frames;
  for (int i = 0; i < count; ++i) {
    cv::Mat f = background.clone();
    const int ax = 20 + (i * 3) % 200;
    a_patch.copyTo(f(cv::Rect(ax, 150, a_patch.cols, a_patch.rows)));
    const int ty = 40 + (i * 2) % 150;
    t_patch.copyTo(f(cv::Rect(440, ty, t_patch.cols, t_patch.rows)));
    frames.push_back(f);
  }
  return frames;
}

std::vector<cv::Mat> video_frames(const std::string& path, int count) {
  video::VideoFeedConfig config;
  config.source = "file";
  config.path = path;
  config.as_fast_as_consumed = true;
  config.encoding = video::FrameEncoding::kBgr8;
  ManualClock clock;
  video::VideoFeed feed(config, video::make_file_source(path), clock);
  std::vector<cv::Mat> frames;
  while (static_cast<int>(frames.size()) < count) {
    auto polled = feed.poll();
    if (!polled) {
      std::fprintf(stderr, "%s\n", polled.error().describe().c_str());
      std::exit(2);
    }
    if (polled->ended) break;
    if (!polled->frame) continue;
    cv::Mat image = video::decode_frame(*polled->frame).value();
    cv::resize(image, image, cv::Size(640, 480));
    frames.push_back(image);
  }
  return frames;
}

struct PassResult {
  Series detect_full, detect_near, detect, verify, track, identity, expression, people, total, identity_per_face, expression_per_face;
  int faces = 0;
};

PassResult run(const VisionConfig& config, const std::vector<cv::Mat>& frames) {
  auto pipeline = VisionPipeline::create(config);
  if (!pipeline) {
    std::fprintf(stderr, "%s\n", pipeline.error().describe().c_str());
    std::exit(2);
  }
  PassResult r;
  Nanos now = 0;
  for (const auto& frame : frames) {
    const VisionOutput out = (*pipeline)->process(frame, now);
    now += millis(66);  // a 15 fps camera
    r.detect.add(out.times.detect_ms);
    (out.times.full_detection ? r.detect_full : r.detect_near).add(out.times.detect_ms);
    r.verify.add(out.times.verify_ms);
    r.track.add(out.times.track_ms);
    r.identity.add(out.times.identity_ms);
    r.expression.add(out.times.expression_ms);
    if (out.times.people_ran) r.people.add(out.times.people_ms);
    r.total.add(out.times.total_ms);
    if (out.times.identity_runs > 0) r.identity_per_face.add(out.times.identity_ms / out.times.identity_runs);
    if (out.times.expression_runs > 0) r.expression_per_face.add(out.times.expression_ms / out.times.expression_runs);
    r.faces += static_cast<int>(out.faces.size());
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  int frames_wanted = 150;
  std::string video_path;
  std::string detector = DetectionConfig{}.detector;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc) frames_wanted = std::max(10, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--video") && i + 1 < argc) video_path = argv[++i];
    else if (!std::strcmp(argv[i], "--detector") && i + 1 < argc) detector = argv[++i];
    else if (!std::strcmp(argv[i], "--json")) json = true;
    else {
      std::fprintf(stderr, "usage: nadine-bench-vision [--frames N] [--video PATH] [--detector haar|lbp|dlib_hog] [--json]\n");
      return 2;
    }
  }
  cv::setNumThreads(1);  // one core, as the goal says; dlib runs single-threaded anyway
  const std::vector<cv::Mat> frames = video_path.empty() ? scene_frames(frames_wanted) : video_frames(video_path, frames_wanted);

  VisionConfig every_frame;
  every_frame.detection.detector = detector;
  every_frame.identity.gallery_dir = "";
  every_frame.identity.identify_hz = 1000;
  every_frame.expression.expression_hz = 1000;
  every_frame.people.person_hz = 1000;
  const PassResult stages = run(every_frame, frames);

  VisionConfig service;  // config.yaml defaults
  service.detection.detector = detector;
  service.identity.gallery_dir = "";
  const PassResult svc = run(service, frames);

  const double core_ms = stages.detect.mean() + stages.verify.mean() + stages.track.mean() + stages.identity.mean();
  const double core_fps = 1000.0 / core_ms;
  const double faces_per_frame = static_cast<double>(stages.faces) / static_cast<double>(frames.size());
  const double expression_hz = 1000.0 / std::max(1e-6, stages.expression_per_face.mean());
  const double service_fps = 1000.0 / svc.total.mean();

  if (json) {
    std::printf(
        "{\"frames\": %zu, \"width\": 640, \"height\": 480, \"threads\": 1, \"detector\": \"%s\", \"faces_per_frame\": %.2f, "
        "\"stage_ms\": {\"detect\": {\"mean\": %.2f, \"p95\": %.2f}, \"detect_full\": {\"mean\": %.2f}, \"detect_near\": {\"mean\": %.2f}, \"verify\": {\"mean\": %.2f}, \"track\": {\"mean\": %.3f}, "
        "\"identity_per_face\": {\"mean\": %.2f, \"p95\": %.2f}, \"expression_per_face\": {\"mean\": %.2f, \"p95\": %.2f}, "
        "\"people\": {\"mean\": %.2f, \"p95\": %.2f}}, \"detect_track_identity_fps\": %.1f, "
        "\"expression_hz_per_face\": %.1f, \"service_fps\": %.1f, \"service_frame_ms\": {\"mean\": %.2f, \"p95\": %.2f}}\n",
        frames.size(), detector.c_str(), faces_per_frame, stages.detect.mean(), stages.detect.percentile(0.95), stages.detect_full.mean(),
        stages.detect_near.mean(), stages.verify.mean(), stages.track.mean(),
        stages.identity_per_face.mean(), stages.identity_per_face.percentile(0.95), stages.expression_per_face.mean(),
        stages.expression_per_face.percentile(0.95), stages.people.mean(), stages.people.percentile(0.95), core_fps,
        expression_hz, service_fps, svc.total.mean(), svc.total.percentile(0.95));
    return 0;
  }
  std::printf("vision pipeline, 640x480, 1 thread, %zu frames (%s), detector %s, %.2f faces per frame\n", frames.size(),
              video_path.empty() ? "Debian sample faces scene" : video_path.c_str(), detector.c_str(), faces_per_frame);
  std::printf("stage (every stage on every frame)     mean ms   p50 ms   p95 ms\n");
  auto row = [](const char* name, const Series& s) {
    std::printf("  %-36s %7.2f  %7.2f  %7.2f\n", name, s.mean(), s.percentile(0.5), s.percentile(0.95));
  };
  row("face detection, full frame (480 wide)", stages.detect_full);
  row("face detection, near tracks", stages.detect_near);
  row("face detection, mean over frames", stages.detect);
  row("verification of new faces (HOG)", stages.verify);
  row("tracking", stages.track);
  row("identity (LBPH), per face", stages.identity_per_face);
  row("landmarks + expression, per face", stages.expression_per_face);
  row("person detection (HOG, 320 wide)", stages.people);
  std::printf("detection + verification + tracking + identity: %.1f fps (goal >= 15)\n", core_fps);
  std::printf("expression: %.1f Hz per face (goal >= 5)\n", expression_hz);
  std::printf("service config (identity %.0f Hz, expression %.0f Hz, people %.0f Hz): %.1f fps, frame mean %.2f ms, p95 %.2f ms\n",
              service.identity.identify_hz, service.expression.expression_hz, service.people.person_hz, service_fps,
              svc.total.mean(), svc.total.percentile(0.95));
  return 0;
}
