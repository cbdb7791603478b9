#include "nadine/vision/expression.h"

#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>

namespace nadine::vision {

const char* to_string(Emotion emotion) {
  switch (emotion) {
    case Emotion::kHappiness: return "happiness";
    case Emotion::kSadness: return "sadness";
    case Emotion::kAnger: return "anger";
    case Emotion::kFear: return "fear";
    case Emotion::kDisgust: return "disgust";
    case Emotion::kSurprise: return "surprise";
    case Emotion::kNeutral: return "neutral";
  }
  return "?";
}

const std::array<Emotion, kEmotionCount>& all_emotions() {
  static const std::array<Emotion, kEmotionCount> all{Emotion::kHappiness, Emotion::kSadness, Emotion::kAnger,
                                                       Emotion::kFear,      Emotion::kDisgust, Emotion::kSurprise,
                                                       Emotion::kNeutral};
  return all;
}

namespace {

double dist(const Landmarks& p, int a, int b) {
  return std::hypot(static_cast<double>(p[a].x - p[b].x), static_cast<double>(p[a].y - p[b].y));
}
double safe_div(double a, double b) { return std::abs(b) > 1e-9 ? a / b : 0.0; }

// Soft "x >= threshold": 0.5 at the threshold, about 0.88 one `scale` beyond it.
double at_least(double x, double threshold, double scale) { return 1.0 / (1.0 + std::exp(-2.0 * (x - threshold) / scale)); }
double at_most(double x, double threshold, double scale) { return at_least(-x, -threshold, scale); }
// Relative change from the baseline, in fractions (0.15 = +15 %).
double rel(double value, double base) { return safe_div(value - base, base); }

double geometric_mean(std::initializer_list<double> values) {
  double log_sum = 0;
  for (double v : values) log_sum += std::log(std::max(v, 1e-9));
  return std::exp(log_sum / static_cast<double>(values.size()));
}

int index_of(Emotion e) { return static_cast<int>(e); }

}  // namespace

ExpressionFeatures compute_features(const Landmarks& p) {
  ExpressionFeatures f;
  const double iod = dist(p, 36, 45);
  f.iod_px = iod;
  const double ear_right = safe_div(dist(p, 37, 41) + dist(p, 38, 40), 2 * dist(p, 36, 39));
  const double ear_left = safe_div(dist(p, 43, 47) + dist(p, 44, 46), 2 * dist(p, 42, 45));
  f.ear = (ear_right + ear_left) / 2;
  f.mar_inner = safe_div(dist(p, 62, 66), dist(p, 60, 64));
  f.mar_outer = safe_div(dist(p, 51, 57), dist(p, 48, 54));
  const double mid_y = (p[51].y + p[57].y) / 2.0;
  f.lift = safe_div((mid_y - p[48].y) + (mid_y - p[54].y), 2 * iod);
  f.mouth_width = safe_div(dist(p, 48, 54), iod);
  f.brow_raise = safe_div(dist(p, 19, 37) + dist(p, 24, 44), 2 * iod);
  f.brow_squeeze = safe_div(dist(p, 21, 22), iod);
  f.upper_lip = safe_div(dist(p, 33, 51), iod);
  f.eye_line_deg = std::atan2(static_cast<double>(p[45].y - p[36].y), static_cast<double>(p[45].x - p[36].x)) * 180.0 /
                   3.14159265358979323846;
  const double eye_mid_x = (p[36].x + p[45].x) / 2.0;
  f.yaw_proxy = safe_div(p[30].x - eye_mid_x, iod);
  return f;
}

ExpressionFeatures dataset_baseline() {
  ExpressionFeatures f;
  f.ear = 0.265;
  f.mar_inner = 0.221;
  f.mar_outer = 0.381;
  f.lift = 0.070;
  f.mouth_width = 0.703;
  f.brow_raise = 0.247;
  f.brow_squeeze = 0.300;
  f.upper_lip = 0.150;
  return f;
}

std::array<float, kEmotionCount> score_expression(const ExpressionFeatures& f, const ExpressionFeatures& b) {
  const double d_lift = f.lift - b.lift;
  const double r_width = rel(f.mouth_width, b.mouth_width);
  const double r_ear = rel(f.ear, b.ear);
  const double r_brow = rel(f.brow_raise, b.brow_raise);
  const double r_squeeze = rel(f.brow_squeeze, b.brow_squeeze);
  const double r_outer = rel(f.mar_outer, b.mar_outer);
  const double r_upper = rel(f.upper_lip, b.upper_lip);
  constexpr double kRel = 0.05;   // softness of relative rules (5 %)
  constexpr double kLift = 0.01;  // softness of lift rules (IOD units)
  constexpr double kMar = 0.05;

  std::array<double, kEmotionCount> s{};
  // Happiness: the lift decides; a wider mouth and narrowed eyes (AU6) make it surer.
  s[index_of(Emotion::kHappiness)] =
      at_least(d_lift, 0.03, kLift) * (0.7 + 0.15 * at_least(r_width, 0.03, kRel) + 0.15 * at_most(r_ear, -0.10, kRel));
  s[index_of(Emotion::kSurprise)] =
      geometric_mean({at_least(r_brow, 0.15, kRel), at_least(r_ear, 0.15, kRel), at_least(f.mar_inner, 0.3, kMar)});
  s[index_of(Emotion::kFear)] = geometric_mean({at_least(r_brow, 0.10, kRel), at_most(r_squeeze, -0.05, kRel),
                                                at_least(r_ear, 0.10, kRel), at_least(r_width, 0.05, kRel)});
  s[index_of(Emotion::kSadness)] = geometric_mean(
      {at_most(d_lift, -0.02, kLift), at_most(r_squeeze, -0.05, kRel), at_most(f.mar_inner, 0.1, kMar)});
  s[index_of(Emotion::kAnger)] = geometric_mean({at_most(r_brow, -0.10, kRel), at_most(r_squeeze, -0.05, kRel),
                                                 at_most(r_ear, -0.10, kRel), at_most(r_outer, -0.15, kRel)});
  s[index_of(Emotion::kDisgust)] = geometric_mean({at_most(r_upper, -0.10, kRel), at_most(d_lift, -0.01, kLift)});
  double strongest = 0;
  for (Emotion e : all_emotions()) {
    if (e != Emotion::kNeutral) strongest = std::max(strongest, s[index_of(e)]);
  }
  s[index_of(Emotion::kNeutral)] = 1.0 - strongest;

  const double total = std::accumulate(s.begin(), s.end(), 0.0);
  std::array<float, kEmotionCount> out{};
  for (int i = 0; i < kEmotionCount; ++i) out[i] = static_cast<float>(s[i] / total);
  return out;
}

void BaselineEstimator::add(const ExpressionFeatures& f, Nanos now) {
  if (ready_) return;
  if (start_ < 0) start_ = now;
  samples_.push_back(f);
  if (now - start_ < duration_ || samples_.size() < 3) return;
  auto median = [&](double ExpressionFeatures::*field) {
    std::vector<double> v;
    for (const auto& s : samples_) v.push_back(s.*field);
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  for (auto field : {&ExpressionFeatures::ear, &ExpressionFeatures::mar_inner, &ExpressionFeatures::mar_outer,
                     &ExpressionFeatures::lift, &ExpressionFeatures::mouth_width, &ExpressionFeatures::brow_raise,
                     &ExpressionFeatures::brow_squeeze, &ExpressionFeatures::upper_lip}) {
    baseline_.*field = median(field);
  }
  ready_ = true;
  samples_.clear();
}

ExpressionFeatures BaselineEstimator::baseline() const { return ready_ ? baseline_ : dataset_baseline(); }

Expression ExpressionSmoother::update(const std::array<float, kEmotionCount>& scores, Nanos now) {
  if (last_ < 0) {
    ema_ = scores;
  } else {
    const double dt = static_cast<double>(std::max<Nanos>(0, now - last_));
    const float alpha = tau_ > 0 ? static_cast<float>(1.0 - std::exp(-dt / static_cast<double>(tau_))) : 1.0f;
    for (int i = 0; i < kEmotionCount; ++i) ema_[i] += alpha * (scores[i] - ema_[i]);
  }
  last_ = now;
  const int best = static_cast<int>(std::max_element(ema_.begin(), ema_.end()) - ema_.begin());
  if (!current_.valid) {
    current_.valid = true;
    current_.label = all_emotions()[best];
  } else if (all_emotions()[best] != current_.label) {
    if (best == pending_label_) ++pending_count_;
    else {
      pending_label_ = best;
      pending_count_ = 1;
    }
    if (pending_count_ >= change_frames_) {
      current_.label = all_emotions()[best];
      pending_label_ = -1;
      pending_count_ = 0;
    }
  } else {
    pending_label_ = -1;
    pending_count_ = 0;
  }
  current_.scores = ema_;
  current_.confidence = ema_[index_of(current_.label)];
  return current_;
}

struct FerPlusClassifier::Impl {
  cv::dnn::Net net;
};

FerPlusClassifier::FerPlusClassifier() : impl_(std::make_unique<Impl>()) {}
FerPlusClassifier::~FerPlusClassifier() = default;

Result<std::unique_ptr<FerPlusClassifier>> FerPlusClassifier::create(const std::string& model_path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(model_path, ec)) {
    return make_error(ErrorCode::kNotFound, "FER+ model " + model_path + " does not exist");
  }
  std::unique_ptr<FerPlusClassifier> out(new FerPlusClassifier());
  try {
    out->impl_->net = cv::dnn::readNetFromONNX(model_path);
  } catch (const cv::Exception& e) {
    return make_error(ErrorCode::kMalformed, "FER+ model " + model_path + ": " + e.what());
  }
  if (out->impl_->net.empty()) return make_error(ErrorCode::kMalformed, "FER+ model " + model_path + " is empty");
  return out;
}

std::array<float, kEmotionCount> FerPlusClassifier::classify(const cv::Mat& frame, const BoxPx& face) {
  std::array<float, kEmotionCount> out{};
  out[index_of(Emotion::kNeutral)] = 1.0f;
  const cv::Rect r = cv::Rect(static_cast<int>(face.x), static_cast<int>(face.y), static_cast<int>(face.width),
                              static_cast<int>(face.height)) &
                     cv::Rect(0, 0, frame.cols, frame.rows);
  if (r.area() <= 0) return out;
  cv::Mat gray;
  if (frame.channels() == 3) cv::cvtColor(frame(r), gray, cv::COLOR_BGR2GRAY);
  else gray = frame(r).clone();
  cv::resize(gray, gray, cv::Size(64, 64), 0, 0, cv::INTER_AREA);
  cv::Mat blob = cv::dnn::blobFromImage(gray, 1.0, cv::Size(64, 64), cv::Scalar(), false, false, CV_32F);
  impl_->net.setInput(blob);
  cv::Mat logits = impl_->net.forward().reshape(1, 1);
  if (logits.cols < 8) return out;
  // FER+ order: neutral, happiness, surprise, sadness, anger, disgust, fear, contempt.
  std::array<double, 8> p{};
  double max_logit = -1e30, total = 0;
  for (int i = 0; i < 8; ++i) max_logit = std::max(max_logit, static_cast<double>(logits.at<float>(0, i)));
  for (int i = 0; i < 8; ++i) total += p[i] = std::exp(logits.at<float>(0, i) - max_logit);
  for (auto& v : p) v /= total;
  out[index_of(Emotion::kNeutral)] = static_cast<float>(p[0]);
  out[index_of(Emotion::kHappiness)] = static_cast<float>(p[1]);
  out[index_of(Emotion::kSurprise)] = static_cast<float>(p[2]);
  out[index_of(Emotion::kSadness)] = static_cast<float>(p[3]);
  out[index_of(Emotion::kAnger)] = static_cast<float>(p[4]);
  out[index_of(Emotion::kDisgust)] = static_cast<float>(p[5] + p[7]);
  out[index_of(Emotion::kFear)] = static_cast<float>(p[6]);
  return out;
}

}  // namespace nadine::vision
