#pragma once
// Plain results of the vision pipeline: what the DDS adapter copies into perception/faces and
// perception/user_state. No OpenCV types, so consumers need no OpenCV headers.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "nadine/common/clock.h"

namespace nadine::vision {

// The agent's seven labels, in this order everywhere (scores arrays use it).
enum class Emotion { kHappiness, kSadness, kAnger, kFear, kDisgust, kSurprise, kNeutral };
constexpr int kEmotionCount = 7;
const char* to_string(Emotion emotion);
const std::array<Emotion, kEmotionCount>& all_emotions();

struct BoxPx {
  float x = 0, y = 0, width = 0, height = 0;
  float cx() const { return x + width / 2; }
  float cy() const { return y + height / 2; }
  float area() const { return width * height; }
};
float iou(const BoxPx& a, const BoxPx& b);

struct Expression {
  bool valid = false;  // false until the expression stage has seen this face
  Emotion label = Emotion::kNeutral;
  float confidence = 0;
  std::array<float, kEmotionCount> scores{};  // in all_emotions() order, sum 1
};

// Where a face or person is, seen from the camera: radians, positive bearing = to the camera's
// left (counter-clockwise seen from above, as in ROS REP 103), positive elevation = up.
struct Location {
  float bearing_rad = 0;
  float elevation_rad = 0;
  float distance_m = 0;  // rough, from the face width
};

struct FaceObservation {
  std::uint32_t track_id = 0;
  std::string user_id;  // empty while unknown
  std::string name;     // empty until someone names the user
  float identity_confidence = 0;  // 0..1
  bool identity_uncertain = false;  // resembles a known user but below the threshold
  BoxPx bbox;
  Location location;
  Expression expression;
};

struct PersonObservation {
  BoxPx bbox;
  float score = 0;
  Location location;  // distance 0: not estimated from a body box
};

// One perception/user_state sample: sent when something about the user changed.
struct UserStateEvent {
  std::string user_id;
  bool present = false;
  bool is_new = false;  // enrolled in this session (first appearance)
  std::string name;
  Expression emotion;
  Location location;
  Nanos last_seen = 0;
  bool is_active_user = false;
  std::string reason;  // what changed: "entered", "left", "active", "emotion", "moved", "named"
};

}  // namespace nadine::vision
