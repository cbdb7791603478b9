#include "nadine/vision/identity_resolver.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>

#include "nadine/common/log.h"

namespace nadine::vision {

double sharpness_of(const cv::Mat& crop) {
  cv::Mat gray = crop;
  if (gray.channels() == 3) cv::cvtColor(crop, gray, cv::COLOR_BGR2GRAY);
  cv::Mat lap;
  cv::Laplacian(gray, lap, CV_64F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(lap, mean, stddev);
  return stddev[0] * stddev[0];
}

bool IdentityResolver::is_good(const CropQuality& q) const {
  return q.face_width_px >= static_cast<float>(config_.min_face_px) && q.sharpness >= config_.min_sharpness &&
         q.frontal && q.eyes_open;
}

TrackIdentity IdentityResolver::current(std::uint32_t track_id) const {
  TrackIdentity out;
  auto it = tracks_.find(track_id);
  if (it == tracks_.end()) return out;
  out.user_id = it->second.user_id;
  out.confidence = it->second.confidence;
  out.uncertain = it->second.uncertain;
  return out;
}

TrackIdentity IdentityResolver::observe(std::uint32_t track_id, const cv::Mat& prepared, const CropQuality& quality,
                                        Nanos now) {
  State& s = tracks_[track_id];
  TrackIdentity out;
  if (s.user_id.empty() == false && !gallery_.has_user(s.user_id)) s.user_id.clear();  // forgotten meanwhile
  if (!is_good(quality) || s.blocked) return current(track_id);

  const GalleryMatch match = gallery_.identify(prepared);
  const std::string vote = match.known ? match.user_id : std::string();
  s.votes.push_back(vote);
  while (static_cast<int>(s.votes.size()) > config_.vote_window) s.votes.pop_front();
  s.uncertain = match.uncertain;

  if (s.user_id.empty()) {
    // Count votes per user in the window.
    std::map<std::string, int> counts;
    for (const auto& v : s.votes) {
      if (!v.empty()) ++counts[v];
    }
    for (const auto& [user, count] : counts) {
      if (count >= config_.votes_to_know) {
        s.user_id = user;
        s.disagreements = 0;
        s.unmatched_good = 0;
        s.candidates.clear();
      }
    }
    if (s.user_id.empty()) {
      if (match.known || match.uncertain) {
        // Looks like someone we know: never enrol a near-duplicate (§5.4), wait for clearer frames.
        s.unmatched_good = 0;
      } else {
        ++s.unmatched_good;
        s.candidates.emplace_back(quality.sharpness, prepared.clone());
        std::sort(s.candidates.begin(), s.candidates.end(),
                  [](const auto& a, const auto& b) { return a.first > b.first; });
        if (static_cast<int>(s.candidates.size()) > config_.samples_per_user) {
          s.candidates.resize(static_cast<std::size_t>(config_.samples_per_user));
        }
      }
      // A track that was someone and stopped matching is the same face (the tracker followed it):
      // it may be recognised again but never enrolled as a second user.
      if (s.unmatched_good >= config_.good_frames_to_enrol && !s.was_known) {
        std::vector<cv::Mat> crops;
        for (auto& [sharp, crop] : s.candidates) crops.push_back(crop);
        auto enrolled = gallery_.enrol(crops);
        if (enrolled) {
          s.user_id = *enrolled;
          s.confidence = 1.0f;
          s.votes.assign(1, s.user_id);
          s.candidates.clear();
          s.unmatched_good = 0;
          last_refresh_[s.user_id] = now;
          ++enrolments_;
          out = current(track_id);
          out.newly_enrolled = true;
          return out;
        }
        log::warn("vision: enrolment failed: {}", enrolled.error().describe());
        s.unmatched_good = 0;
      }
    }
    if (!s.user_id.empty()) s.confidence = match.user_id == s.user_id ? match.confidence : 0.5f;
    return current(track_id);
  }

  if (match.known && match.user_id == s.user_id) {
    s.disagreements = 0;
    s.confidence = match.confidence;
    // Refresh only from clearly genuine frames, so a wrong match cannot slowly take over a user.
    const bool strong = gallery_.lower_is_closer() ? match.score <= 0.85 * gallery_.threshold()
                                                   : match.score >= gallery_.threshold() + 0.1;
    auto last = last_refresh_.find(s.user_id);
    const bool due = last == last_refresh_.end() ||
                     now - last->second >= static_cast<Nanos>(config_.refresh_interval_s * 1e9);
    if (strong && due) {
      if (auto added = gallery_.add_sample(s.user_id, prepared); added) last_refresh_[s.user_id] = now;
    }
  } else if (++s.disagreements >= config_.disagreements_to_drop) {
    s.user_id.clear();
    s.was_known = true;
    s.confidence = 0;
    s.disagreements = 0;
    s.votes.clear();
    s.unmatched_good = 0;
  }
  return current(track_id);
}

Status IdentityResolver::forget(const std::string& user_id) {
  for (auto& [id, s] : tracks_) {
    if (s.user_id == user_id) {
      s.user_id.clear();
      s.blocked = true;
      s.votes.clear();
      s.candidates.clear();
    }
  }
  last_refresh_.erase(user_id);
  return gallery_.forget(user_id);
}

}  // namespace nadine::vision
