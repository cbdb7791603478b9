#pragma once
// Open-set identity per track (perception.md §5): a track becomes a known user after the gallery
// matches that user on votes_to_know of the last vote_window good frames, keeps it until
// disagreements_to_drop consecutive good frames disagree, and is enrolled as a new user after
// good_frames_to_enrol good frames without a match or a near miss (never from a track that already
// had an identity: the same face must not become a second user). Known users get fresh samples
// at most once per refresh interval, only from strong matches.
#include <opencv2/core.hpp>

#include <cstdint>
#include <deque>
#include <map>
#include <set>
#include <string>

#include "nadine/common/clock.h"
#include "nadine/vision/face_gallery.h"

namespace nadine::vision {

struct CropQuality {
  float face_width_px = 0;
  double sharpness = 0;  // variance of the Laplacian of the prepared crop
  bool frontal = true;   // eye line within ±15° and not turned away (when landmarks are known)
  bool eyes_open = true; // EAR above the blink level (when landmarks are known)
};
double sharpness_of(const cv::Mat& crop);

struct TrackIdentity {
  std::string user_id;  // empty: unknown
  float confidence = 0;
  bool uncertain = false;
  bool newly_enrolled = false;  // this observation enrolled the user
};

class IdentityResolver {
 public:
  IdentityResolver(IdentityConfig config, FaceGallery& gallery) : config_(std::move(config)), gallery_(gallery) {}

  bool is_good(const CropQuality& quality) const;
  // One identity check of a track with a prepared crop; returns the track's identity after it.
  TrackIdentity observe(std::uint32_t track_id, const cv::Mat& prepared, const CropQuality& quality, Nanos now);
  TrackIdentity current(std::uint32_t track_id) const;
  void drop_track(std::uint32_t track_id) { tracks_.erase(track_id); }
  // Removes the user from the gallery; tracks that showed them stay unknown and are never
  // re-enrolled while they last (the person asked to be forgotten).
  Status forget(const std::string& user_id);

  std::uint64_t enrolments() const { return enrolments_; }

 private:
  struct State {
    std::string user_id;
    float confidence = 0;
    bool uncertain = false;
    std::deque<std::string> votes;  // "" = no match, per good frame
    int disagreements = 0;
    int unmatched_good = 0;
    std::vector<std::pair<double, cv::Mat>> candidates;  // (sharpness, crop) while unknown
    bool blocked = false;  // forgotten: never enrol from this track
    bool was_known = false;  // lost its identity: never enrol a second user from this track
  };

  IdentityConfig config_;
  FaceGallery& gallery_;
  std::map<std::uint32_t, State> tracks_;
  std::map<std::string, Nanos> last_refresh_;
  std::uint64_t enrolments_ = 0;
};

}  // namespace nadine::vision
