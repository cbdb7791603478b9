#pragma once
// The animation engine's configuration: section `animation:` (services/animation-engine/config.yaml).
#include <nadine/common/config.h>

#include <cstdint>
#include <string>

#include "nadine/animation/expression.h"
#include "nadine/animation/gaze.h"
#include "nadine/animation/gesture.h"
#include "nadine/animation/idle.h"
#include "nadine/animation/lip_sync.h"
#include "nadine/animation/speech_synthesizer.h"

namespace nadine::animation {

struct SpeechConfig {
  Prosody prosody;                     // voice, rate_wpm, pitch, pitch_range, volume
  double rate_arousal_gain = 0.15;     // rate × (1 + gain·arousal): a calm mood speaks slower
  double pitch_arousal_gain = 8.0;     // pitch + gain·arousal
  double pitch_pleasure_gain = 4.0;    // pitch + gain·pleasure
  double chunk_ms = 20.0;              // speech/audio_out chunk length
  double prebuffer_ms = 60.0;          // audio is handed out this far ahead of its play time
  double interrupt_fade_ms = 100.0;    // barge-in: audio ramps to silence within this
  std::string espeak_data_path;        // empty: the system's espeak-ng-data
  int max_text_chars = 4000;           // longer segments are rejected
  bool interrupt_on_listening = true;  // agent_status listening while speaking = barge-in
  bool replace_on_new_response = true; // a new response_id interrupts the one playing
};

// The body while the agent thinks (agent status `thinking`: from the confirmed end of the user's
// turn to the first word of the answer). The gaze averts up/sideways at once (gaze.think_*); after
// a statement (not a question) an answer later than `backchannel_after_ms` gets a small nod.
struct ThinkingConfig {
  double backchannel_after_ms = 700;          // 0 = never
  std::string backchannel_category = "agreement";  // gesture clips of this category
  double backchannel_intensity = 0.0;         // 0 = the clip's smallest amplitude scaling
};

struct AnimationConfig {
  std::string rig_file = "configs/robots/nadine.yaml";  // relative to the project root
  std::string gestures_dir = "configs/gestures";
  int tick_hz = 50;                // 50 (hobby servos) or 100 (Dynamixel); 10..200 accepted
  std::uint64_t seed = 1;          // every random draw (blinks, gaze, gestures) comes from it
  int realtime_priority = 0;       // > 0: the frame loop runs under SCHED_FIFO at this priority
  SpeechConfig speech;
  LipSyncConfig lip_sync;
  ExpressionConfig expression;
  GestureConfig gestures;
  GazeConfig gaze;
  IdleConfig idle;
  ThinkingConfig thinking;
};

// Reads the `animation:` section; every key range-checked, unknown keys rejected. Throws ConfigError.
AnimationConfig read_animation_config(ConfigNode node);

}  // namespace nadine::animation
