#include "nadine/vision/expression.h"

#include "nadine/vision/face_detector.h"
#include "test_images.h"

using namespace nadine;
using namespace nadine::vision;
using namespace nadine::vision::test;

namespace {

// The predictor loads once for the whole test binary (about 1 s).
const LandmarkPredictor& predictor() {
  static std::unique_ptr<LandmarkPredictor> loaded = [] {
    auto p = LandmarkPredictor::create(require_path(kLandmarkModel));
    REQUIRE(p.ok());
    return std::move(p.value());
  }();
  return *loaded;
}

Landmarks astronaut_landmarks() {
  // The §6 reference figures were measured this way: dlib HOG without upsampling on plain grey,
  // the predictor on the colour image. (The box matters: a Haar box moves EAR by about 0.02.)
  const cv::Mat image = load_image(kAstronaut);
  cv::Mat gray;
  cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  const auto faces = DlibHogDetector::create(false)->detect(gray);
  REQUIRE(faces.size() == 1);
  return predictor().predict(image, faces[0].first);
}

float iod(const Landmarks& p) { return static_cast<float>(cv::norm(p[36] - p[45])); }

void move(Landmarks& p, std::initializer_list<int> indices, float dx, float dy) {
  for (int i : indices) p[static_cast<std::size_t>(i)] += cv::Point2f(dx, dy);
}

Emotion top_label(const std::array<float, kEmotionCount>& scores) {
  return all_emotions()[static_cast<std::size_t>(std::max_element(scores.begin(), scores.end()) - scores.begin())];
}

}  // namespace

TEST_CASE("astronaut's landmark features match the reference figures") {
  const ExpressionFeatures f = compute_features(astronaut_landmarks());
  CHECK(f.ear == Approx(0.338).margin(0.01));
  CHECK(f.mouth_width == Approx(0.733).margin(0.01));
  CHECK(f.lift == Approx(0.133).margin(0.01));
  CHECK(std::abs(f.eye_line_deg) < 15.0);  // an upright, frontal face
  CHECK(std::abs(f.yaw_proxy) < 0.25);
}

TEST_CASE("the happiness rule fires for astronaut against the dataset baseline") {
  const auto scores = score_expression(compute_features(astronaut_landmarks()), dataset_baseline());
  CHECK(top_label(scores) == Emotion::kHappiness);
  CHECK(scores[static_cast<int>(Emotion::kHappiness)] > 0.5f);
}

TEST_CASE("each expression feature moves the right way when the landmarks move") {
  const Landmarks base = astronaut_landmarks();
  const ExpressionFeatures f0 = compute_features(base);
  const float u = 0.05f * iod(base);  // a twentieth of the inter-ocular distance

  Landmarks corners_up = base;
  move(corners_up, {48, 54}, 0, -u);
  CHECK(compute_features(corners_up).lift > f0.lift + 0.04);

  Landmarks mouth_open = base;
  move(mouth_open, {66, 65, 67, 57, 56, 58}, 0, 3 * u);
  CHECK(compute_features(mouth_open).mar_inner > f0.mar_inner + 0.1);
  CHECK(compute_features(mouth_open).mar_outer > f0.mar_outer + 0.1);

  Landmarks eyes_closing = base;
  move(eyes_closing, {37, 38, 43, 44}, 0, 0.5f * u);
  move(eyes_closing, {41, 40, 47, 46}, 0, -0.5f * u);
  CHECK(compute_features(eyes_closing).ear < f0.ear - 0.05);

  Landmarks brows_up = base;
  move(brows_up, {17, 18, 19, 20, 21, 22, 23, 24, 25, 26}, 0, -u);
  CHECK(compute_features(brows_up).brow_raise > f0.brow_raise + 0.03);

  Landmarks brows_together = base;
  move(brows_together, {17, 18, 19, 20, 21}, u, 0);   // right brow (image left) moves right
  move(brows_together, {22, 23, 24, 25, 26}, -u, 0);  // left brow moves left
  CHECK(compute_features(brows_together).brow_squeeze < f0.brow_squeeze - 0.05);

  Landmarks wide_mouth = base;
  move(wide_mouth, {48}, -u, 0);
  move(wide_mouth, {54}, u, 0);
  CHECK(compute_features(wide_mouth).mouth_width > f0.mouth_width + 0.05);

  Landmarks upper_lip_up = base;
  move(upper_lip_up, {50, 51, 52}, 0, -u);
  CHECK(compute_features(upper_lip_up).upper_lip < f0.upper_lip - 0.03);

  // Moving one part leaves the unrelated features alone.
  CHECK(compute_features(brows_up).lift == Approx(f0.lift));
  CHECK(compute_features(corners_up).brow_raise == Approx(f0.brow_raise));
}

TEST_CASE("the rules map feature deltas to the seven labels") {
  const ExpressionFeatures b = dataset_baseline();
  CHECK(top_label(score_expression(b, b)) == Emotion::kNeutral);

  ExpressionFeatures happy = b;
  happy.lift += 0.05;
  happy.mouth_width *= 1.06;
  happy.ear *= 0.85;
  CHECK(top_label(score_expression(happy, b)) == Emotion::kHappiness);

  ExpressionFeatures surprise = b;
  surprise.brow_raise *= 1.25;
  surprise.ear *= 1.25;
  surprise.mar_inner = 0.45;
  CHECK(top_label(score_expression(surprise, b)) == Emotion::kSurprise);

  ExpressionFeatures fear = b;
  fear.brow_raise *= 1.15;
  fear.brow_squeeze *= 0.85;
  fear.ear *= 1.15;
  fear.mouth_width *= 1.10;
  fear.mar_inner = 0.15;
  CHECK(top_label(score_expression(fear, b)) == Emotion::kFear);

  ExpressionFeatures sad = b;
  sad.lift -= 0.04;
  sad.brow_squeeze *= 0.88;
  sad.mar_inner = 0.02;
  CHECK(top_label(score_expression(sad, b)) == Emotion::kSadness);

  ExpressionFeatures anger = b;
  anger.brow_raise *= 0.82;
  anger.brow_squeeze *= 0.88;
  anger.ear *= 0.82;
  anger.mar_outer *= 0.75;
  CHECK(top_label(score_expression(anger, b)) == Emotion::kAnger);

  ExpressionFeatures disgust = b;
  disgust.upper_lip *= 0.8;
  disgust.lift -= 0.015;
  CHECK(top_label(score_expression(disgust, b)) == Emotion::kDisgust);

  const auto scores = score_expression(happy, b);
  float total = 0;
  for (float s : scores) total += s;
  CHECK(total == Approx(1.0f));
}

TEST_CASE("the smoothed label changes only after three consecutive frames agree") {
  ExpressionSmoother smoother(millis(500), 3);
  std::array<float, kEmotionCount> neutral{};
  neutral[static_cast<int>(Emotion::kNeutral)] = 1;
  std::array<float, kEmotionCount> happy{};
  happy[static_cast<int>(Emotion::kHappiness)] = 1;
  CHECK(smoother.update(neutral, 0).label == Emotion::kNeutral);
  // One happy spike among neutral frames never flips the label.
  smoother.update(happy, millis(200));
  smoother.update(neutral, millis(400));
  CHECK(smoother.current().label == Emotion::kNeutral);
  std::vector<Emotion> labels;
  for (int i = 0; i < 8; ++i) labels.push_back(smoother.update(happy, millis(600) + millis(200) * i).label);
  // The EMA needs a few frames before happy leads, then three more before the label moves.
  const auto first_happy = std::find(labels.begin(), labels.end(), Emotion::kHappiness);
  REQUIRE(first_happy != labels.end());
  CHECK(first_happy - labels.begin() >= 2);
  CHECK(labels.back() == Emotion::kHappiness);
  CHECK(smoother.current().confidence > 0.8f);
}

TEST_CASE("the neutral baseline is the median of the first seconds, the dataset's before") {
  BaselineEstimator baseline(millis(2000));
  CHECK(baseline.baseline().lift == Approx(dataset_baseline().lift));
  for (int i = 0; i <= 20; ++i) {
    ExpressionFeatures f = dataset_baseline();
    f.lift = i == 7 ? 0.5 : 0.02;  // one outlier frame
    baseline.add(f, millis(100) * i);
  }
  REQUIRE(baseline.ready());
  CHECK(baseline.baseline().lift == Approx(0.02));
  ExpressionFeatures later = dataset_baseline();
  later.lift = 0.3;
  baseline.add(later, millis(5000));  // frozen once ready
  CHECK(baseline.baseline().lift == Approx(0.02));
}

TEST_CASE("a missing landmark or FER+ model is a clear error") {
  CHECK(LandmarkPredictor::create("/nonexistent/shape.dat").error().code == ErrorCode::kNotFound);
  CHECK(FerPlusClassifier::create("/nonexistent/ferplus.onnx").error().code == ErrorCode::kNotFound);
}
