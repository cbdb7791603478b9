#include "nadine/vision/user_state_tracker.h"

#include <cmath>

namespace nadine::vision {

namespace {
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
}

UserStateEvent UserStateTracker::make_event(const std::string& id, const User& u, const std::string& reason) const {
  UserStateEvent e;
  e.user_id = id;
  e.present = u.present;
  e.is_new = u.is_new;
  e.name = u.name;
  e.emotion = u.expression;
  e.location = u.location;
  e.last_seen = u.last_seen;
  e.is_active_user = u.present && id == active_;
  e.reason = reason;
  return e;
}

void UserStateTracker::set_voice_direction(float bearing_rad, Nanos now) { voice_ = std::make_pair(bearing_rad, now); }

bool UserStateTracker::is_present(const std::string& user_id) const {
  auto it = users_.find(user_id);
  return it != users_.end() && it->second.present;
}

namespace {
constexpr Nanos kActiveHold = millis(1000);      // an active user missed this long keeps the role
constexpr double kActiveFrontalMargin = 0.25;    // a rival must be this much more frontal...
constexpr float kActiveCloserFactor = 0.8f;      // ...or this much closer (policy closest)
}  // namespace

std::string UserStateTracker::choose_active(const std::vector<UserSighting>& seen, Nanos now) const {
  std::vector<const UserSighting*> candidates;
  for (const auto& s : seen) {
    auto it = users_.find(s.user_id);
    if (it != users_.end() && it->second.present) candidates.push_back(&s);
  }
  if (candidates.empty()) {
    // Nobody present is in view: keep the active user while they are still present (a glance away).
    return is_present(active_) ? active_ : std::string();
  }
  const std::string& policy = config_.active_policy;
  if (policy == "speaking" && voice_ && now - voice_->second <= config_.voice_hold) {
    const UserSighting* best = nullptr;
    double best_diff = config_.speaker_match_deg;
    for (const auto* s : candidates) {
      const double diff = std::abs(s->location.bearing_rad - voice_->first) * kRadToDeg;
      if (diff <= best_diff) {
        best_diff = diff;
        best = s;
      }
    }
    if (best) return best->user_id;
  }
  // Hysteresis: the active user keeps the role through a frame where their face was missed and
  // against rivals that are only a little better; otherwise two similar faces swap it (and a
  // user_state goes out) on every frame.
  const UserSighting* current = nullptr;
  for (const auto* s : candidates) {
    if (s->user_id == active_) current = s;
  }
  if (!current && is_present(active_)) {
    auto it = users_.find(active_);
    if (now - it->second.last_seen <= kActiveHold) return active_;
  }
  if (policy == "speaking" || policy == "facing") {
    // Most frontal face; ties (within 0.1) go to the closer one.
    const UserSighting* best = nullptr;
    for (const auto* s : candidates) {
      if (!best || s->frontalness > best->frontalness + 0.1 ||
          (std::abs(s->frontalness - best->frontalness) <= 0.1 && s->location.distance_m < best->location.distance_m)) {
        best = s;
      }
    }
    if (current && best->frontalness < current->frontalness + kActiveFrontalMargin) return active_;
    return best->user_id;
  }
  const UserSighting* closest = nullptr;
  for (const auto* s : candidates) {
    if (!closest || s->location.distance_m < closest->location.distance_m) closest = s;
  }
  if (current && closest->location.distance_m > current->location.distance_m * kActiveCloserFactor) return active_;
  return closest->user_id;
}

std::vector<UserStateEvent> UserStateTracker::update(const std::vector<UserSighting>& seen, Nanos now) {
  std::vector<UserStateEvent> events;
  std::map<std::string, const UserSighting*> seen_now;
  for (const auto& s : seen) seen_now[s.user_id] = &s;

  std::vector<std::pair<std::string, std::string>> changes;  // (user, reason), emitted after active is known
  for (const auto& [id, sighting] : seen_now) {
    User& u = users_[id];
    if (now - u.last_seen > config_.leave_after) u.seen_frames = 0;  // a long gap restarts the count
    ++u.seen_frames;
    u.last_seen = now;
    u.location = sighting->location;
    if (sighting->expression.valid) u.expression = sighting->expression;
    u.frontalness = sighting->frontalness;
    if (sighting->newly_enrolled) u.is_new = true;
    if (!sighting->name.empty() && sighting->name != u.name) {
      u.name = sighting->name;
      if (u.present) changes.emplace_back(id, "named");
    }
    if (!u.present) {
      if (u.seen_frames >= config_.enter_frames) {
        u.present = true;
        u.published_location = u.location;
        u.published_emotion = u.expression.label;
        u.published_emotion_valid = u.expression.valid;
        changes.emplace_back(id, "entered");
      }
      continue;
    }
    if (u.expression.valid && (!u.published_emotion_valid || u.expression.label != u.published_emotion)) {
      u.published_emotion = u.expression.label;
      u.published_emotion_valid = true;
      changes.emplace_back(id, "emotion");
    } else if (std::abs(u.location.bearing_rad - u.published_location.bearing_rad) * kRadToDeg >= config_.move_deg) {
      u.published_location = u.location;
      changes.emplace_back(id, "moved");
    }
  }
  for (auto& [id, u] : users_) {
    if (u.present && !seen_now.count(id) && now - u.last_seen > config_.leave_after) {
      u.present = false;
      u.seen_frames = 0;
      changes.emplace_back(id, "left");
    }
  }

  const std::string previous_active = active_;
  active_ = choose_active(seen, now);
  for (const auto& [id, reason] : changes) {
    const User& u = users_[id];
    UserStateEvent e = make_event(id, u, reason);
    // is_new only on the first "entered" of a user enrolled this session.
    e.is_new = reason == "entered" && u.is_new && !u.announced_new;
    events.push_back(std::move(e));
    if (reason == "entered" && u.is_new) users_[id].announced_new = true;
  }
  if (previous_active != active_) {
    auto already = [&](const std::string& id) {
      for (const auto& e : events) {
        if (e.user_id == id) return true;
      }
      return false;
    };
    if (!previous_active.empty() && users_.count(previous_active) && !already(previous_active)) {
      events.push_back(make_event(previous_active, users_[previous_active], "active"));
    }
    if (!active_.empty() && !already(active_)) events.push_back(make_event(active_, users_[active_], "active"));
  }
  return events;
}

std::optional<UserStateEvent> UserStateTracker::forget(const std::string& user_id, Nanos now) {
  auto it = users_.find(user_id);
  if (it == users_.end()) return std::nullopt;
  const bool was_present = it->second.present;
  it->second.present = false;
  UserStateEvent e = make_event(user_id, it->second, "forgotten");
  users_.erase(it);
  if (active_ == user_id) active_.clear();
  if (!was_present) return std::nullopt;
  return e;
}

}  // namespace nadine::vision
