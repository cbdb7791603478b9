#include "nadine/vision/face_tracker.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace nadine::vision {

float iou(const BoxPx& a, const BoxPx& b) {
  const float x1 = std::max(a.x, b.x);
  const float y1 = std::max(a.y, b.y);
  const float x2 = std::min(a.x + a.width, b.x + b.width);
  const float y2 = std::min(a.y + a.height, b.y + b.height);
  const float inter = std::max(0.0f, x2 - x1) * std::max(0.0f, y2 - y1);
  const float uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0f;
}

namespace {

// Intersection over the smaller box's area: 1 when one box lies inside the other.
float overlap_of_smaller(const BoxPx& a, const BoxPx& b) {
  const float x1 = std::max(a.x, b.x), y1 = std::max(a.y, b.y);
  const float x2 = std::min(a.x + a.width, b.x + b.width), y2 = std::min(a.y + a.height, b.y + b.height);
  const float inter = std::max(0.0f, x2 - x1) * std::max(0.0f, y2 - y1);
  const float smaller = std::min(a.area(), b.area());
  return smaller > 0 ? inter / smaller : 0.0f;
}

}  // namespace

BoxPx FaceTracker::predict(const Track& t, Nanos now) const {
  const float dt = static_cast<float>(to_seconds(now - t.last_seen));
  BoxPx p = t.box;
  p.x += t.vx * dt;
  p.y += t.vy * dt;
  return p;
}

void FaceTracker::confirm_if_ready(Track& t) {
  if (!t.confirmed_ && t.verified && t.hits >= config_.confirm_hits) {
    t.confirmed_ = true;
    ++confirmed_count_;
  }
}

void FaceTracker::mark_verified(std::uint32_t track_id) {
  for (auto& t : tracks_) {
    if (t.id != track_id) continue;
    t.verified = true;
    confirm_if_ready(t);
  }
}

const std::vector<Track>& FaceTracker::update(const std::vector<BoxPx>& detections, Nanos now) {
  dropped_.clear();
  for (auto& t : tracks_) t.detection_index = -1;

  // Greedy association, best pairs first. A pair qualifies by IoU with the predicted box, or,
  // for a fast move, by a centre within half a face width of the prediction at a similar size.
  std::vector<std::tuple<float, std::size_t, std::size_t>> pairs;
  for (std::size_t ti = 0; ti < tracks_.size(); ++ti) {
    const BoxPx predicted = predict(tracks_[ti], now);
    for (std::size_t di = 0; di < detections.size(); ++di) {
      const BoxPx& d = detections[di];
      float score = iou(predicted, d);
      if (score < config_.iou_match) {
        const float dist = std::hypot(predicted.cx() - d.cx(), predicted.cy() - d.cy());
        const float size_ratio = d.width / std::max(1.0f, predicted.width);
        if (dist < 0.5f * predicted.width && size_ratio > 0.67f && size_ratio < 1.5f) {
          score = static_cast<float>(config_.iou_match) * (1.0f - dist / predicted.width);
        } else {
          continue;
        }
      }
      pairs.emplace_back(score, ti, di);
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) { return std::get<0>(a) > std::get<0>(b); });
  std::vector<bool> detection_used(detections.size(), false);
  for (const auto& [score, ti, di] : pairs) {
    Track& t = tracks_[ti];
    if (t.detection_index >= 0 || detection_used[di]) continue;
    detection_used[di] = true;
    const BoxPx& d = detections[di];
    const float dt = static_cast<float>(to_seconds(now - t.last_seen));
    const float a = static_cast<float>(config_.box_smoothing);
    if (dt > 0) {
      // Velocity from raw detections, lightly smoothed, so the prediction follows steady motion.
      const float vx = (d.cx() - t.last_detection.cx()) / dt;
      const float vy = (d.cy() - t.last_detection.cy()) / dt;
      t.vx = 0.5f * t.vx + 0.5f * vx;
      t.vy = 0.5f * t.vy + 0.5f * vy;
    }
    const BoxPx predicted = predict(t, now);
    t.box = BoxPx{a * d.x + (1 - a) * predicted.x, a * d.y + (1 - a) * predicted.y,
                  a * d.width + (1 - a) * predicted.width, a * d.height + (1 - a) * predicted.height};
    t.last_detection = d;
    t.detection_index = static_cast<int>(di);
    t.last_seen = now;
    ++t.hits;
    confirm_if_ready(t);
  }

  // Tracks not seen for too long go; tentative ones go at their first miss (likely false positives).
  std::vector<Track> kept;
  for (auto& t : tracks_) {
    const bool expired = !t.matched_now() && (now - t.last_seen > config_.max_missed || !t.confirmed());
    if (expired) dropped_.push_back(t.id);
    else kept.push_back(std::move(t));
  }
  tracks_ = std::move(kept);

  for (std::size_t di = 0; di < detections.size(); ++di) {
    if (detection_used[di]) continue;
    // A second box on a face already tracked (another scale or a part of it) starts nothing.
    bool duplicate = false;
    for (const auto& existing : tracks_) duplicate = duplicate || overlap_of_smaller(existing.box, detections[di]) > 0.5f;
    if (duplicate) continue;
    Track t;
    t.id = next_id_++;
    t.box = detections[di];
    t.last_detection = detections[di];
    t.detection_index = static_cast<int>(di);
    t.first_seen = now;
    t.last_seen = now;
    t.hits = 1;
    t.verified = !require_verification_;
    confirm_if_ready(t);
    tracks_.push_back(std::move(t));
  }
  return tracks_;
}

}  // namespace nadine::vision
