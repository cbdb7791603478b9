#pragma once
// Expression from 68 landmarks (perception.md §6): geometric features normalised by the
// inter-ocular distance, classified as deltas from the user's own neutral baseline into the seven
// labels, smoothed over time. FER+ (ONNX through cv::dnn) replaces the rules when configured.
#include <opencv2/core.hpp>

#include <array>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "nadine/common/clock.h"
#include "nadine/common/result.h"
#include "nadine/vision/landmarks.h"
#include "nadine/vision/vision_types.h"

namespace nadine::vision {

struct ExpressionFeatures {
  double ear = 0;           // eye aspect ratio, both eyes averaged
  double mar_inner = 0;     // d(62,66) / d(60,64)
  double mar_outer = 0;     // d(51,57) / d(48,54)
  double lift = 0;          // lip-corner lift over IOD (image y down, so up is positive)
  double mouth_width = 0;   // d(48,54) / IOD
  double brow_raise = 0;    // (d(19,37) + d(24,44)) / (2 IOD)
  double brow_squeeze = 0;  // d(21,22) / IOD
  double upper_lip = 0;     // d(33,51) / IOD
  // Pose cues, not expression: used for quality gates and for "facing the robot".
  double iod_px = 0;
  double eye_line_deg = 0;  // angle of the line from 36 to 45
  double yaw_proxy = 0;     // nose tip offset from the eye midpoint over IOD (0 = frontal)
};

ExpressionFeatures compute_features(const Landmarks& points);
// Medians of the landmark annotations shipped with dlib's example faces (43 faces; squeeze and
// upper lip measured the same way): the baseline before a user's own is known.
ExpressionFeatures dataset_baseline();

// Rule scores (perception.md §6 table) as a distribution over all_emotions(); neutral is what
// no rule claims.
std::array<float, kEmotionCount> score_expression(const ExpressionFeatures& features, const ExpressionFeatures& baseline);

// Median of the features seen during the first `duration` after the first sample.
class BaselineEstimator {
 public:
  explicit BaselineEstimator(Nanos duration) : duration_(duration) {}
  void add(const ExpressionFeatures& f, Nanos now);
  bool ready() const { return ready_; }
  // The user's baseline once ready, the dataset's before.
  ExpressionFeatures baseline() const;

 private:
  Nanos duration_;
  Nanos start_ = -1;
  bool ready_ = false;
  std::vector<ExpressionFeatures> samples_;
  ExpressionFeatures baseline_;
};

// EMA over the scores with time constant `tau`, and a label that changes only after the same new
// argmax won `change_frames` updates in a row.
class ExpressionSmoother {
 public:
  ExpressionSmoother(Nanos tau, int change_frames) : tau_(tau), change_frames_(change_frames) {}
  Expression update(const std::array<float, kEmotionCount>& scores, Nanos now);
  const Expression& current() const { return current_; }

 private:
  Nanos tau_;
  int change_frames_;
  Nanos last_ = -1;
  std::array<float, kEmotionCount> ema_{};
  Expression current_;
  int pending_label_ = -1;
  int pending_count_ = 0;
};

// FER+ emotion-ferplus-8.onnx: 64x64 grey crop -> 8 scores (neutral, happiness, surprise, sadness,
// anger, disgust, fear, contempt); contempt is folded into disgust.
class FerPlusClassifier {
 public:
  static Result<std::unique_ptr<FerPlusClassifier>> create(const std::string& model_path);
  ~FerPlusClassifier();
  std::array<float, kEmotionCount> classify(const cv::Mat& frame, const BoxPx& face);

 private:
  FerPlusClassifier();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nadine::vision
