#pragma once
// The `vision:` section (services/vision/config.yaml). Plain structs with defaults; read_vision_config
// checks every key and rejects unknown ones.
#include <string>

#include "nadine/common/clock.h"
#include "nadine/common/config.h"

namespace nadine::vision {

struct DetectionConfig {
  std::string detector = "haar";  // haar | lbp | dlib_hog | yunet
  std::string cascade_path;       // empty: Debian's frontalface_default (haar) / lbpcascade_frontalface (lbp)
  std::string yunet_model;        // ONNX; setting it selects YuNet
  double scale_factor = 1.1;      // cascade pyramid step
  int min_neighbors = 3;          // cascade votes per face (the tracker drops one-frame false positives)
  int min_face_px = 36;           // smallest face searched, in frame pixels
  int detect_width = 480;         // full-frame searches scale wider frames down to this (0: never)
  double yunet_score = 0.9;       // YuNet score threshold
  double full_frame_hz = 5;       // full-frame searches per second; frames between search near tracks only
  std::string contrast = "clahe"; // clahe | equalize | none: grey preprocessing for cascades and HOG
  // A cascade's new face becomes a track only when dlib's HOG detector also finds it (none: off).
  std::string verify = "dlib_hog";  // dlib_hog | none; cascades only
};

struct TrackingConfig {
  double iou_match = 0.25;     // minimum IoU of a detection with a track's predicted box
  Nanos max_missed = millis(1000);  // a track survives this long without detections (occlusion)
  int confirm_hits = 2;        // detections before a track is reported
  double box_smoothing = 0.5;  // weight of the new detection in the box (1: no smoothing)
};

struct IdentityConfig {
  std::string recognizer = "lbph";  // lbph | sface (needs sface_model and detection.yunet_model)
  std::string sface_model;
  double threshold = 0;             // 0: backend default (LBPH distance 85, SFace cosine 0.363)
  double uncertain_threshold = 0;   // 0: default (LBPH 95, SFace 0.30): between the two = "uncertain"
  double identify_hz = 10;          // identity checks per track per second
  int vote_window = 5;              // good frames considered
  int votes_to_know = 3;            // matches in the window to take an identity
  int disagreements_to_drop = 5;    // consecutive mismatches before an identity is dropped
  int good_frames_to_enrol = 10;    // unmatched good frames before a new user is enrolled
  int samples_per_user = 8;         // crops kept per user
  double refresh_interval_s = 20;   // at most one new sample per user per interval
  int min_face_px = 64;             // quality gate: face width in frame pixels
  double min_sharpness = 20;        // quality gate: variance of the Laplacian of the 100x100 crop
  std::string gallery_dir = "vision/gallery";  // persisted gallery; relative: in robot.data_dir; empty: memory only
};

struct ExpressionConfig {
  bool enabled = true;
  std::string landmark_model = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
  std::string ferplus_model;  // emotion-ferplus-8.onnx; setting it replaces the landmark rules
  double expression_hz = 5;   // landmark + expression runs per track per second
  double baseline_s = 2.5;    // a user's neutral baseline: median over this long after first sight
  double smoothing_s = 0.5;   // EMA time constant of the scores
  int change_frames = 3;      // consecutive frames before the label changes
};

struct PeopleConfig {
  bool enabled = true;
  double person_hz = 2;   // HOG person detection rate
  int detect_width = 320; // HOG runs on the frame scaled to this width
};

struct CameraConfig {
  double hfov_deg = 60;    // horizontal field of view
  double vfov_deg = 0;     // 0: from hfov and the aspect ratio (square pixels)
  double face_width_m = 0.15;
};

struct UsersConfig {
  int enter_frames = 3;           // identified frames before a user is "present"
  Nanos leave_after = millis(3000);  // unseen this long -> "left"
  double move_deg = 10;           // bearing change that republishes the state
  std::string active_policy = "speaking";  // speaking | facing | closest (speaking falls back to facing)
  double speaker_match_deg = 15;  // a voice direction within this of a face makes it the speaker
  Nanos voice_hold = millis(2000);  // how long a voice direction stays valid
};

struct VisionConfig {
  int camera_id = -1;  // process frames of this camera only; -1: every camera
  DetectionConfig detection;
  TrackingConfig tracking;
  IdentityConfig identity;
  ExpressionConfig expression;
  PeopleConfig people;
  CameraConfig camera;
  UsersConfig users;
};

// Reads the `vision:` node. Throws ConfigError naming file, line and key.
VisionConfig read_vision_config(ConfigNode node);

}  // namespace nadine::vision
