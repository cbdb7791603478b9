// nadine-vision-eval: runs the real vision pipeline over a video file or an image folder, with the
// file's own timing, and prints what it would report: detections per frame, faces (confirmed
// tracks) per frame, tracks started and confirmed, users enrolled and the user_state changes.
// A quality measurement, not a test: use it to see false positives and enrolment behaviour.
//
//   nadine-vision-eval (--video PATH | --folder DIR) [--fps F] [--width W] [--frames N]
//                      [--set section.key=value]... [--dump DIR] [--events] [--tracks]
//
// --set overrides a `vision:` key (e.g. --set detection.min_neighbors=5); the rest are the
// config.yaml defaults, with the gallery in memory. --dump writes every frame with the
// detections (thin red) and reported faces (green, "track/user") drawn, for looking at them.
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "nadine/common/clock.h"
#include "nadine/common/config.h"
#include "nadine/video/video_source.h"
#include "nadine/vision/face_gallery.h"
#include "nadine/vision/vision_config.h"
#include "nadine/vision/vision_pipeline.h"

using namespace nadine;
using namespace nadine::vision;

namespace {

int usage() {
  std::fprintf(stderr,
               "usage: nadine-vision-eval (--video PATH | --folder DIR) [--fps F] [--width W] [--frames N]\n"
               "                          [--set section.key=value]... [--dump DIR] [--events] [--tracks]\n");
  return 2;
}

// "detection.min_neighbors=5" -> vision: {detection: {min_neighbors: 5}}; values stay YAML scalars.
bool add_override(YAML::Node& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) return false;
  const std::string path = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  std::vector<std::string> parts;
  for (std::size_t start = 0;;) {
    const auto dot = path.find('.', start);
    parts.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = chain.back()[parts[i]];
    if (!next.IsDefined() || next.IsNull()) {
      chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
      next = chain.back()[parts[i]];
    }
    chain.push_back(next);
  }
  chain.back()[parts.back()] = YAML::Load(value);
  return true;
}

struct TrackSummary {
  int first_frame = -1, last_frame = -1, frames_reported = 0;
  std::set<std::string> users;
  float mean_width = 0;
};

}  // namespace

int main(int argc, char** argv) {
  std::string video_path, folder_path, dump_dir;
  double fps = 0;
  int width = 0;
  long max_frames = -1;
  bool print_events = false, print_tracks = false;
  YAML::Node overrides(YAML::NodeType::Map);
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--video" && has_value) video_path = argv[++i];
    else if (arg == "--folder" && has_value) folder_path = argv[++i];
    else if (arg == "--fps" && has_value) fps = std::atof(argv[++i]);
    else if (arg == "--width" && has_value) width = std::atoi(argv[++i]);
    else if (arg == "--frames" && has_value) max_frames = std::atol(argv[++i]);
    else if (arg == "--dump" && has_value) dump_dir = argv[++i];
    else if (arg == "--set" && has_value) {
      if (!add_override(overrides, argv[++i])) return usage();
    } else if (arg == "--events") print_events = true;
    else if (arg == "--tracks") print_tracks = true;
    else return usage();
  }
  if (video_path.empty() == folder_path.empty()) return usage();

  VisionConfig config;
  try {
    YAML::Node root;
    root["vision"] = overrides;
    if (!overrides["identity"] || !overrides["identity"]["gallery_dir"]) root["vision"]["identity"]["gallery_dir"] = "";
    ConfigNode node = ConfigNode::parse(YAML::Dump(root), "--set");
    config = read_vision_config(node.child("vision"));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  cv::setNumThreads(1);

  video::VideoFeedConfig feed_config;
  feed_config.source = video_path.empty() ? "folder" : "file";
  feed_config.path = video_path.empty() ? folder_path : video_path;
  feed_config.as_fast_as_consumed = true;
  feed_config.encoding = video::FrameEncoding::kBgr8;
  feed_config.resize_width = width;
  ManualClock feed_clock;
  auto source = video_path.empty() ? video::make_folder_source(folder_path) : video::make_file_source(video_path);
  const double source_fps = [&] {
    if (fps > 0) return fps;
    if (source->open().ok() && source->native_fps() > 0) return source->native_fps();
    return 10.0;
  }();
  source->close();
  video::VideoFeed feed(feed_config, std::move(source), feed_clock);

  auto created = VisionPipeline::create(config);
  if (!created) {
    std::fprintf(stderr, "%s\n", created.error().describe().c_str());
    return 2;
  }
  VisionPipeline& pipeline = **created;
  if (!dump_dir.empty()) std::filesystem::create_directories(dump_dir);

  const Nanos frame_period = static_cast<Nanos>(1e9 / source_fps);
  Nanos now = kNanosPerSecond;
  long frames = 0, detections = 0, faces = 0, frames_with_face = 0, frames_with_several = 0;
  std::map<std::uint32_t, TrackSummary> tracks;
  std::map<std::string, int> entered;
  std::vector<std::string> event_lines;
  cv::Size frame_size;
  while (max_frames < 0 || frames < max_frames) {
    auto polled = feed.poll();
    if (!polled) {
      std::fprintf(stderr, "%s\n", polled.error().describe().c_str());
      return 2;
    }
    if (polled->ended) break;
    if (!polled->frame) continue;
    auto image = video::decode_frame(*polled->frame);
    if (!image) {
      std::fprintf(stderr, "%s\n", image.error().describe().c_str());
      return 2;
    }
    frame_size = image->size();
    const VisionOutput out = pipeline.process(*image, now);
    detections += static_cast<long>(out.detections.size());
    faces += static_cast<long>(out.faces.size());
    if (!out.faces.empty()) ++frames_with_face;
    if (out.faces.size() > 1) ++frames_with_several;
    for (const auto& f : out.faces) {
      TrackSummary& t = tracks[f.track_id];
      if (t.first_frame < 0) t.first_frame = static_cast<int>(frames);
      t.last_frame = static_cast<int>(frames);
      t.mean_width += (f.bbox.width - t.mean_width) / static_cast<float>(++t.frames_reported);
      if (!f.user_id.empty()) t.users.insert(f.user_id);
    }
    for (const auto& e : out.user_events) {
      if (e.reason == "entered") ++entered[e.user_id];
      char line[256];
      std::snprintf(line, sizeof line, "  t=%6.2fs frame %5ld %-8s %-6s present=%d new=%d emotion=%s bearing=%.1f deg",
                    to_seconds(now - kNanosPerSecond), frames, e.reason.c_str(), e.user_id.c_str(), e.present, e.is_new,
                    e.emotion.valid ? to_string(e.emotion.label) : "-", e.location.bearing_rad * 57.2958f);
      event_lines.push_back(line);
    }
    if (!dump_dir.empty()) {
      cv::Mat shown = image->clone();
      for (const auto& b : out.detections) {
        cv::rectangle(shown, cv::Rect(cv::Point(int(b.x), int(b.y)), cv::Size(int(b.width), int(b.height))),
                      cv::Scalar(0, 0, 255), 1);
      }
      for (const auto& f : out.faces) {
        const cv::Rect r(cv::Point(int(f.bbox.x), int(f.bbox.y)), cv::Size(int(f.bbox.width), int(f.bbox.height)));
        cv::rectangle(shown, r, cv::Scalar(0, 255, 0), 2);
        cv::putText(shown, std::to_string(f.track_id) + "/" + (f.user_id.empty() ? "?" : f.user_id),
                    cv::Point(r.x, std::max(12, r.y - 4)), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 255, 0), 1);
      }
      char name[64];
      std::snprintf(name, sizeof name, "frame_%05ld.jpg", frames);
      cv::imwrite((std::filesystem::path(dump_dir) / name).string(), shown);
    }
    ++frames;
    now += frame_period;
  }
  if (frames == 0) {
    std::fprintf(stderr, "no frames read\n");
    return 2;
  }

  int enrolled_twice = 0;
  for (const auto& [user, count] : entered) enrolled_twice += count > 1 ? 1 : 0;
  std::printf("%s: %ld frames %dx%d at %.1f fps, detector %s (min_neighbors %d, min_face_px %d), confirm_hits %d\n",
              feed_config.path.c_str(), frames, frame_size.width, frame_size.height, source_fps,
              config.detection.detector.c_str(), config.detection.min_neighbors, config.detection.min_face_px,
              config.tracking.confirm_hits);
  std::printf("detections per frame      %.2f\n", static_cast<double>(detections) / static_cast<double>(frames));
  std::printf("faces per frame           %.2f   (frames with a face %.1f %%, with more than one %.1f %%)\n",
              static_cast<double>(faces) / static_cast<double>(frames), 100.0 * frames_with_face / frames,
              100.0 * frames_with_several / frames);
  std::printf("tracks started            %llu\n", static_cast<unsigned long long>(pipeline.tracks_started()));
  std::printf("tracks confirmed          %llu\n", static_cast<unsigned long long>(pipeline.tracks_confirmed()));
  std::printf("users enrolled            %zu\n", pipeline.gallery().users().size());
  std::printf("user entries (entered)    %zu users, %d entered more than once\n", entered.size(), enrolled_twice);
  if (print_tracks) {
    std::printf("confirmed tracks: id  frames (first-last)  mean width px  users\n");
    for (const auto& [id, t] : tracks) {
      std::string users;
      for (const auto& u : t.users) users += (users.empty() ? "" : ",") + u;
      std::printf("  %4u  %5d (%d-%d)  %6.0f  %s\n", id, t.frames_reported, t.first_frame, t.last_frame, t.mean_width,
                  users.empty() ? "-" : users.c_str());
    }
  }
  if (print_events) {
    std::printf("user_state changes:\n");
    for (const auto& line : event_lines) std::printf("%s\n", line.c_str());
  }
  return 0;
}
