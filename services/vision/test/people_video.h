#pragma once
// A video of two people coming and going, built from Debian's images (issue 7's "done when"):
// person A (the astronaut, python3-skimage) ~4 s, an empty room ~3 s, person B (Tom Cruise, dlib's
// examples, libdlib19.1) ~4 s, empty again, then A again at another place. 640x480, 15 fps, MJPG
// AVI through cv::VideoWriter. Each head drifts a little so frames are not copies of each other.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <string>
#include <vector>

#include "nadine/common/result.h"

namespace nadine::vision::test {

inline const char* kPersonAImage = "/usr/lib/python3/dist-packages/skimage/data/astronaut.png";           // python3-skimage
inline const char* kPersonBImage = "/usr/share/doc/libdlib19.1/examples/faces/Tom_Cruise_avp_2014_4.jpg";  // libdlib19.1

struct PeopleVideoSegment {
  char who;      // 'A', 'B' or '-' (nobody)
  int frames;    // at 15 fps
  int x, y;      // where the head patch starts (top left)
  int dx;        // drift per frame, px
};

// A 4 s, empty 3 s, B 4 s, empty 3 s, A 4 s (at another place): 270 frames, 18 s.
inline std::vector<PeopleVideoSegment> people_video_script() {
  return {{'A', 60, 120, 130, 1}, {'-', 45, 0, 0, 0}, {'B', 60, 380, 110, -1}, {'-', 45, 0, 0, 0},
          {'A', 60, 330, 150, -1}};
}

inline Status write_people_video(const std::string& path) {
  const cv::Mat a = cv::imread(kPersonAImage), b = cv::imread(kPersonBImage);
  if (a.empty()) return make_error(ErrorCode::kNotFound, std::string(kPersonAImage) + " is missing: install python3-skimage");
  if (b.empty()) return make_error(ErrorCode::kNotFound, std::string(kPersonBImage) + " is missing: install libdlib19.1");
  const cv::Mat a_patch = a(cv::Rect(128, 20, 190, 210)).clone();  // head and shoulders, face ~90 px
  cv::Mat b_patch;
  cv::resize(b(cv::Rect(0, 120, 565, 620)), b_patch, cv::Size(), 0.24, 0.24, cv::INTER_AREA);  // face ~110 px
  // A plain room: a soft vertical gradient, as a wall behind the robot's user.
  cv::Mat room(480, 640, CV_8UC3);
  for (int y = 0; y < room.rows; ++y) room.row(y).setTo(cv::Scalar(150 - y / 12, 145 - y / 12, 135 - y / 16));

  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 15.0, room.size());
  if (!writer.isOpened()) return make_error(ErrorCode::kUnavailable, "cannot write " + path + " (MJPG)");
  for (const auto& segment : people_video_script()) {
    for (int i = 0; i < segment.frames; ++i) {
      cv::Mat frame = room.clone();
      if (segment.who != '-') {
        const cv::Mat& patch = segment.who == 'A' ? a_patch : b_patch;
        const int x = std::clamp(segment.x + segment.dx * i, 0, frame.cols - patch.cols);
        patch.copyTo(frame(cv::Rect(x, segment.y, patch.cols, patch.rows)));
      }
      writer.write(frame);
    }
  }
  writer.release();
  return {};
}

}  // namespace nadine::vision::test
