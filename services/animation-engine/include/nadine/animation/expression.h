#pragma once
// Facial expression from the affect state: the emotion label and intensity select action units
// (rig.emotions → rig.action_units gains), channel = Σ gain·weight·I^0.7, over a tonic mood
// baseline (pleasure → lip corners, arousal → lid opening). Emotion overrides mood on the channels
// it touches. Onset, hold, offset envelope; an expression held longer than hold_max_ms relaxes to
// sustain_level (macro-expressions last 0.5–4 s) until the affect state re-triggers it.
//
// Output: override (neutral + delta) on the face channels, additive deltas on the mouth group so a
// smile survives speech (expression.md §5.2, §5.7).
#include <string>
#include <vector>

#include "nadine/animation/motion.h"
#include "nadine/animation/rig.h"
#include "nadine/animation/timeline.h"

namespace nadine::animation {

struct Pad {
  float pleasure = 0.0f;
  float arousal = 0.0f;
  float dominance = 0.0f;
};

struct AffectInput {
  std::string emotion = "neutral";  // happiness, sadness, anger, fear, disgust, surprise, neutral
  float intensity = 0.0f;           // 0..1
  Pad mood;                         // -1..1 each
};

struct ExpressionConfig {
  double onset_ms = 300.0;
  double offset_ms = 500.0;
  double hold_max_ms = 4000.0;
  double sustain_level = 0.4;        // share of the expression kept after hold_max_ms
  double intensity_exponent = 0.7;   // f(I) = I^exponent
  double retrigger_delta = 0.15;     // an intensity rise this large restarts the envelope
  double mood_corner_gain = 0.15;    // pleasure → lip corners
  double mood_lid_gain = 0.1;        // arousal → upper lid opening
};

class Expression {
 public:
  Expression(const Rig& rig, ExpressionConfig config);

  void set_affect(const AffectInput& affect, Nanos now);
  void update(Nanos now, LayerPose& out);

  // The channel deltas the current emotion asks for at full envelope (for tests and logs).
  std::vector<float> emotion_deltas(const std::string& emotion, float intensity) const;
  const std::string& emotion() const { return emotion_; }

 private:
  std::vector<float> target_for(const AffectInput& affect, double emotion_scale) const;
  void retarget(Nanos now, Nanos duration, double emotion_scale);

  const Rig& rig_;
  ExpressionConfig config_;
  std::vector<bool> mouth_;    // additive channels
  std::vector<bool> touched_;  // channels any emotion or the mood can move
  AffectInput affect_;
  std::string emotion_ = "neutral";
  float intensity_ = 0.0f;
  Nanos emotion_since_ = 0;
  bool sustaining_ = false;
  std::vector<Fade> channel_;  // deltas
};

}  // namespace nadine::animation
