#pragma once
// Lip sync: the viseme timeline of the utterance being played → mouth channels (the channels the
// rig's viseme poses name), override on the lip-sync layer.
//
// Co-articulation: the jaw follows a critically damped filter aimed at the pose `anticipation`
// ahead, so it opens toward a vowel during the consonant before it (Rhubarb's HH rule) and stays
// in phase despite the filter lag; lips use a faster first-order filter. Bilabials (PP) close the
// lips fully for at least `min_closure_ms` even when espeak's phoneme is shorter or falls between
// two ticks; PP and FF bypass the filters (they dominate their neighbours).
#include <memory>
#include <vector>

#include "nadine/animation/motion.h"
#include "nadine/animation/rig.h"
#include "nadine/animation/timeline.h"
#include "nadine/animation/viseme.h"

namespace nadine::animation {

struct LipSyncConfig {
  double jaw_time_constant_ms = 25.0;   // critically damped jaw filter, 1/ω
  double lip_time_constant_ms = 20.0;   // first-order lip filter
  double anticipation_ms = 30.0;        // jaw/lip targets are taken this far ahead
  double min_closure_ms = 40.0;         // bilabial closure held at least this long (2 frames at 50 Hz)
  double release_ms = 150.0;            // layer fade-out after the last utterance ends
  double interrupt_fade_ms = 100.0;     // barge-in: to sil and layer released within this
};

class LipSync {
 public:
  LipSync(const Rig& rig, LipSyncConfig config);

  // Plays `timeline` whose 0 ms is the first audio sample at `audio_anchor`. The mouth leads the
  // audio by the rig's lip_lead_ms.
  void start(std::shared_ptr<const VisemeTimeline> timeline, Nanos audio_anchor, Nanos now);
  // Re-anchors the running utterance (the audio sink reported the real playback start).
  void reanchor(Nanos audio_anchor) { anchor_ = audio_anchor; }
  // The utterance ended normally: mouth to rest, layer released after release_ms.
  void finish(Nanos now);
  // Barge-in: mouth to rest and layer released within interrupt_fade_ms.
  void interrupt(Nanos now);

  // Advances the filters to `now` and writes the mouth channels into `out` (override).
  void update(Nanos now, double dt_s, LayerPose& out);

  // The viseme the timeline holds at the mouth's current time (sil when silent).
  Viseme current_viseme() const { return current_viseme_; }
  const VisemeKey* current_key() const;
  bool speaking() const { return timeline_ != nullptr; }
  // True once the layer has fully released (weight 0).
  bool released(Nanos now) const { return weight_.value(now) <= 0.0 && !timeline_; }

 private:
  std::vector<float> pose_for(const VisemeKey* key) const;  // indexed like mouth_channels_

  const Rig& rig_;
  LipSyncConfig config_;
  std::vector<int> mouth_channels_;                 // rig indices the viseme poses touch
  std::vector<std::vector<float>> viseme_pose_;     // [viseme][mouth channel], absolute
  int jaw_slot_ = -1;                               // position of jaw_open in mouth_channels_

  std::shared_ptr<const VisemeTimeline> timeline_;
  Nanos anchor_ = 0;
  double last_audio_ms_ = -1e9;
  int cursor_ = 0;
  Nanos closure_until_ = 0;
  Viseme current_viseme_ = Viseme::kSil;
  int current_index_ = -1;
  std::vector<CriticallyDamped> jaw_;   // one per mouth channel (used for the jaw)
  std::vector<double> lips_;            // first-order state per mouth channel
  Fade weight_{0.0};
};

}  // namespace nadine::animation
