#pragma once
// The gallery of known faces: several crops per user, a recogniser trained on them (LBPH by
// default, SFace when configured), persisted in a directory per recogniser so that samples of
// different models are never compared. User ids are "u-" + a number (at most 11 characters).
#include <opencv2/core.hpp>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nadine/common/result.h"
#include "nadine/vision/face_detector.h"
#include "nadine/vision/vision_config.h"

namespace nadine::vision {

struct GalleryMatch {
  std::string user_id;  // nearest user, empty when the gallery is empty
  double score = 0;     // LBPH: histogram distance (lower = closer); SFace: cosine similarity
  bool known = false;   // passes the threshold
  bool uncertain = false;  // misses the threshold, but within the uncertain band
  float confidence = 0;  // 0..1, 0.5 at the threshold
};

class FaceGallery {
 public:
  // Opens (or creates) the gallery under config.gallery_dir/<recognizer>/ and loads it.
  static Result<std::unique_ptr<FaceGallery>> create(const IdentityConfig& config);
  ~FaceGallery();

  // The recogniser's input made from a frame and a detection: LBPH a 100x100 equalised grey crop,
  // SFace a 112x112 aligned crop (needs YuNet landmarks). Errors for boxes outside the frame.
  Result<cv::Mat> prepare(const cv::Mat& frame_bgr, const FaceDetection& detection) const;
  GalleryMatch identify(const cv::Mat& prepared) const;

  // A new user from these prepared crops; returns the id.
  Result<std::string> enrol(const std::vector<cv::Mat>& prepared);
  // Adds a sample to a user, replacing the oldest (but never the first) beyond samples_per_user.
  Status add_sample(const std::string& user_id, const cv::Mat& prepared);
  // Removes every crop and recogniser entry of the user, on disk too.
  Status forget(const std::string& user_id);
  Status set_name(const std::string& user_id, const std::string& name);

  bool has_user(const std::string& user_id) const;
  std::string name_of(const std::string& user_id) const;
  std::vector<std::string> users() const;
  std::size_t sample_count(const std::string& user_id) const;
  const std::string& recognizer_name() const;
  double threshold() const;
  double uncertain_threshold() const;
  // Lower score = closer for LBPH, higher for SFace.
  bool lower_is_closer() const;

  class Backend;  // recogniser-specific part, defined in face_gallery.cpp

 private:
  struct Sample {
    cv::Mat crop;
    std::string file;  // relative to the gallery directory
  };
  struct User {
    std::string name;
    int label = 0;
    std::vector<Sample> samples;
    std::uint64_t next_sample = 0;
  };

  FaceGallery(IdentityConfig config, std::unique_ptr<Backend> backend);
  Status load();
  Status save_index() const;
  Status write_sample(const std::string& user_id, User& user, Sample& sample);
  void retrain();

  IdentityConfig config_;
  std::unique_ptr<Backend> backend_;
  std::string dir_;  // empty: memory only
  std::map<std::string, User> users_;
  std::uint64_t next_user_number_ = 1;
  int next_label_ = 1;
};

}  // namespace nadine::vision
