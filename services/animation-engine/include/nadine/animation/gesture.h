#pragma once
// Gesture and pose clips keyed by interaction category (expression.md §5.8): keyframes per
// channel in YAML (configs/gestures/*.yaml), smoothstep-eased between keys, played on the gesture
// layer (override, masked to the clip's channels). Clips blend in from the current output value
// (the layer weight fades, never the clip's first key), and a newer clip overrides an older one on
// the channels they share while the older keeps running underneath and resumes when the newer
// ends (NVIDIA UMIM override policy). Amplitudes scale with emotion intensity and arousal.
#include <nadine/common/config.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "nadine/animation/motion.h"
#include "nadine/animation/rig.h"
#include "nadine/animation/timeline.h"

namespace nadine::animation {

struct Keyframe {
  double t_ms = 0.0;
  float value = 0.0f;
};

struct ClipTrack {
  int channel = -1;
  std::vector<Keyframe> keys;  // ascending t_ms
  float sample(double t_ms) const;
};

struct GestureClip {
  std::string name;
  std::vector<std::string> categories;
  std::vector<ClipTrack> tracks;
  double duration_ms = 0.0;
  double stroke_ms = 0.0;      // BML sync point the stroke aligns on; default duration / 2
  double blend_in_ms = 200.0;
  double blend_out_ms = 300.0;
  bool interruptible = true;
  double min_gap_ms = 4000.0;  // no replay of this clip sooner than this
};

class GestureLibrary {
 public:
  // Reads every *.yaml in `dir` (sorted by name), each holding `clips: [...]`. Throws ConfigError.
  static GestureLibrary load_dir(const std::filesystem::path& dir, const Rig& rig);
  // Reads one clip list (a `clips:` sequence under `node`). Throws ConfigError.
  void read(ConfigNode node, const Rig& rig);

  const GestureClip* by_name(const std::string& name) const;
  std::vector<const GestureClip*> by_category(const std::string& category) const;
  const std::vector<GestureClip>& clips() const { return clips_; }

 private:
  std::vector<GestureClip> clips_;
};

// Lower-case, spaces and dashes to underscores: "Small talk" → "small_talk".
std::string normalise_category(std::string category);

struct StrokeAlignment {
  double delay_ms = 0.0;    // start this long after the speech anchor
  double prep_scale = 1.0;  // preparation phase time scale (≥ min_scale)
};
// Lands the stroke on the first word onset reachable with the preparation phase scaled down to at
// most `min_scale`; when none is, starts at once unscaled (expression.md §5.4).
StrokeAlignment align_stroke(double stroke_ms, const std::vector<double>& word_onsets_ms, double min_scale = 0.7);

struct GestureConfig {
  double amplitude_intensity_gain = 0.4;  // amplitude × (1 + gain·(intensity − 0.5))
  double amplitude_arousal_gain = 0.3;    // amplitude × (1 + gain·arousal)
  double min_prep_scale = 0.7;
  double interrupt_fade_ms = 200.0;
};

class GesturePlayer {
 public:
  GesturePlayer(const Rig& rig, const GestureLibrary& library, GestureConfig config, std::uint64_t seed);

  // Picks a clip: the named one if it exists, else one of the category's family not used within
  // its min_gap (seeded choice). nullptr when nothing fits.
  const GestureClip* choose(const std::string& category, const std::string& gesture, Nanos now);
  // Schedules a clip to start at `start` (may be in the future).
  void play(const GestureClip& clip, Nanos start, double prep_scale, float intensity, float arousal);
  // Fades out every interruptible clip.
  void interrupt(Nanos now);

  void update(Nanos now, LayerPose& out);
  std::size_t active_count() const { return active_.size(); }
  std::vector<std::string> active_names() const;

 private:
  struct Active {
    const GestureClip* clip;
    Nanos start;
    double prep_scale;
    float amplitude;
    Nanos fade_out_at = -1;  // interrupted: fade out from here
  };
  double real_duration_ms(const Active& a) const;

  const Rig& rig_;
  const GestureLibrary& library_;
  GestureConfig config_;
  std::mt19937_64 rng_;
  std::vector<Active> active_;
  std::map<std::string, Nanos> last_played_;
  std::vector<float> acc_value_, acc_weight_;
};

}  // namespace nadine::animation
