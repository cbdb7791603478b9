#pragma once
// Who is here: per identified user, presence with enter/leave hysteresis, the active user
// (speaking, facing or closest), and a UserStateEvent whenever something the agent cares about
// changed (entered, left, became or stopped being active, emotion label, moved, named).
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "nadine/common/clock.h"
#include "nadine/vision/vision_config.h"
#include "nadine/vision/vision_types.h"

namespace nadine::vision {

struct UserSighting {
  std::string user_id;
  std::string name;
  bool newly_enrolled = false;  // enrolled during this session
  Location location;
  Expression expression;
  double frontalness = 0;  // 1 = looking straight at the camera, 0 = profile or unknown
};

class UserStateTracker {
 public:
  explicit UserStateTracker(UsersConfig config) : config_(std::move(config)) {}

  // One processed frame: the identified users in it. Returns the changes, in a stable order.
  std::vector<UserStateEvent> update(const std::vector<UserSighting>& seen, Nanos now);
  // A voice came from this bearing (radians, positive left); the "speaking" policy uses it.
  void set_voice_direction(float bearing_rad, Nanos now);
  // The user was forgotten: emits a final "left" state if they were present.
  std::optional<UserStateEvent> forget(const std::string& user_id, Nanos now);

  const std::string& active_user() const { return active_; }
  bool is_present(const std::string& user_id) const;

 private:
  struct User {
    std::string name;
    bool present = false;
    bool is_new = false;
    bool announced_new = false;
    int seen_frames = 0;
    Nanos last_seen = 0;
    Location location;
    Location published_location;
    Expression expression;
    Emotion published_emotion = Emotion::kNeutral;
    bool published_emotion_valid = false;
    double frontalness = 0;
  };
  UserStateEvent make_event(const std::string& id, const User& u, const std::string& reason) const;
  std::string choose_active(const std::vector<UserSighting>& seen, Nanos now) const;

  UsersConfig config_;
  std::map<std::string, User> users_;
  std::string active_;
  std::optional<std::pair<float, Nanos>> voice_;
};

}  // namespace nadine::vision
