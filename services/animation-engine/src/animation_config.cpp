#include "nadine/animation/animation_config.h"

namespace nadine::animation {

namespace {

void read_speech(ConfigNode n, SpeechConfig& c) {
  n.get("voice", c.prosody.voice);
  if (c.prosody.voice.empty()) n.fail("voice", "must name an espeak-ng voice");
  n.get("rate_wpm", c.prosody.rate_wpm, 80, 450);
  n.get("pitch", c.prosody.pitch, 0, 100);
  n.get("pitch_range", c.prosody.pitch_range, 0, 100);
  n.get("volume", c.prosody.volume, 0, 200);
  n.get("rate_arousal_gain", c.rate_arousal_gain, 0.0, 0.9);
  n.get("pitch_arousal_gain", c.pitch_arousal_gain, 0.0, 50.0);
  n.get("pitch_pleasure_gain", c.pitch_pleasure_gain, 0.0, 50.0);
  n.get("chunk_ms", c.chunk_ms, 5.0, 100.0);
  n.get("prebuffer_ms", c.prebuffer_ms, 0.0, 1000.0);
  n.get("interrupt_fade_ms", c.interrupt_fade_ms, 0.0, 200.0);
  n.get("espeak_data_path", c.espeak_data_path);
  n.get("max_text_chars", c.max_text_chars, 1, 100000);
  n.get("interrupt_on_listening", c.interrupt_on_listening);
  n.get("replace_on_new_response", c.replace_on_new_response);
  n.finish();
}

void read_lip_sync(ConfigNode n, LipSyncConfig& c) {
  n.get("jaw_time_constant_ms", c.jaw_time_constant_ms, 0.0, 500.0);
  n.get("lip_time_constant_ms", c.lip_time_constant_ms, 0.0, 500.0);
  n.get("anticipation_ms", c.anticipation_ms, 0.0, 200.0);
  n.get("min_closure_ms", c.min_closure_ms, 0.0, 200.0);
  n.get("release_ms", c.release_ms, 0.0, 2000.0);
  n.get("interrupt_fade_ms", c.interrupt_fade_ms, 0.0, 200.0);
  n.finish();
}

void read_expression(ConfigNode n, ExpressionConfig& c) {
  n.get("onset_ms", c.onset_ms, 0.0, 5000.0);
  n.get("offset_ms", c.offset_ms, 0.0, 5000.0);
  n.get("hold_max_ms", c.hold_max_ms, 100.0, 60000.0);
  n.get("sustain_level", c.sustain_level, 0.0, 1.0);
  n.get("intensity_exponent", c.intensity_exponent, 0.1, 3.0);
  n.get("retrigger_delta", c.retrigger_delta, 0.0, 1.0);
  n.get("mood_corner_gain", c.mood_corner_gain, 0.0, 1.0);
  n.get("mood_lid_gain", c.mood_lid_gain, 0.0, 1.0);
  n.finish();
}

void read_gestures(ConfigNode n, GestureConfig& c) {
  n.get("amplitude_intensity_gain", c.amplitude_intensity_gain, 0.0, 2.0);
  n.get("amplitude_arousal_gain", c.amplitude_arousal_gain, 0.0, 2.0);
  n.get("min_prep_scale", c.min_prep_scale, 0.1, 1.0);
  n.get("interrupt_fade_ms", c.interrupt_fade_ms, 0.0, 2000.0);
  n.finish();
}

// min ≤ mean ≤ max for the duration triples.
void check_order(ConfigNode& n, const std::string& key, double lo, double mean, double hi) {
  if (!(lo <= mean && mean <= hi)) n.fail(key, "needs min ≤ mean ≤ max");
}

void read_gaze(ConfigNode n, GazeConfig& c) {
  n.get("lognormal_sigma", c.lognormal_sigma, 0.0, 2.0);
  n.get("listen_look_mean_s", c.listen_look_mean_s, 0.1, 60.0);
  n.get("listen_look_min_s", c.listen_look_min_s, 0.05, 60.0);
  n.get("listen_look_max_s", c.listen_look_max_s, 0.05, 60.0);
  check_order(n, "listen_look_mean_s", c.listen_look_min_s, c.listen_look_mean_s, c.listen_look_max_s);
  n.get("listen_avert_mean_s", c.listen_avert_mean_s, 0.05, 60.0);
  n.get("listen_avert_min_s", c.listen_avert_min_s, 0.05, 60.0);
  n.get("listen_avert_max_s", c.listen_avert_max_s, 0.05, 60.0);
  check_order(n, "listen_avert_mean_s", c.listen_avert_min_s, c.listen_avert_mean_s, c.listen_avert_max_s);
  n.get("speak_look_mean_s", c.speak_look_mean_s, 0.05, 60.0);
  n.get("speak_look_min_s", c.speak_look_min_s, 0.05, 60.0);
  n.get("speak_look_max_s", c.speak_look_max_s, 0.05, 60.0);
  check_order(n, "speak_look_mean_s", c.speak_look_min_s, c.speak_look_mean_s, c.speak_look_max_s);
  n.get("speak_avert_mean_s", c.speak_avert_mean_s, 0.05, 60.0);
  n.get("speak_avert_min_s", c.speak_avert_min_s, 0.05, 60.0);
  n.get("speak_avert_max_s", c.speak_avert_max_s, 0.05, 60.0);
  check_order(n, "speak_avert_mean_s", c.speak_avert_min_s, c.speak_avert_mean_s, c.speak_avert_max_s);
  n.get("turn_start_avert_mean_s", c.turn_start_avert_mean_s, 0.0, 10.0);
  n.get("turn_end_look_ms", c.turn_end_look_ms, 0.0, 5000.0);
  n.get("think_avert_mean_s", c.think_avert_mean_s, 0.05, 60.0);
  n.get("think_avert_min_s", c.think_avert_min_s, 0.05, 60.0);
  n.get("think_avert_max_s", c.think_avert_max_s, 0.05, 60.0);
  check_order(n, "think_avert_mean_s", c.think_avert_min_s, c.think_avert_mean_s, c.think_avert_max_s);
  n.get("avert_yaw_min_deg", c.avert_yaw_min_deg, 0.0, 90.0);
  n.get("avert_yaw_max_deg", c.avert_yaw_max_deg, 0.0, 90.0);
  if (c.avert_yaw_min_deg > c.avert_yaw_max_deg) n.fail("avert_yaw_max_deg", "must be ≥ avert_yaw_min_deg");
  n.get("avert_pitch_min_deg", c.avert_pitch_min_deg, -45.0, 45.0);
  n.get("avert_pitch_max_deg", c.avert_pitch_max_deg, -45.0, 45.0);
  if (c.avert_pitch_min_deg > c.avert_pitch_max_deg) n.fail("avert_pitch_max_deg", "must be ≥ avert_pitch_min_deg");
  n.get("think_pitch_min_deg", c.think_pitch_min_deg, -45.0, 45.0);
  n.get("think_pitch_max_deg", c.think_pitch_max_deg, -45.0, 45.0);
  if (c.think_pitch_min_deg > c.think_pitch_max_deg) n.fail("think_pitch_max_deg", "must be ≥ think_pitch_min_deg");
  n.get("scan_yaw_deg", c.scan_yaw_deg, 0.0, 90.0);
  n.get("scan_pitch_deg", c.scan_pitch_deg, 0.0, 45.0);
  n.get("scan_fixation_mean_s", c.scan_fixation_mean_s, 0.05, 10.0);
  n.get("scan_fixation_min_s", c.scan_fixation_min_s, 0.05, 10.0);
  n.get("scan_fixation_max_s", c.scan_fixation_max_s, 0.05, 10.0);
  check_order(n, "scan_fixation_mean_s", c.scan_fixation_min_s, c.scan_fixation_mean_s, c.scan_fixation_max_s);
  n.get("micro_saccade_deg", c.micro_saccade_deg, 0.0, 5.0);
  n.get("micro_interval_mean_s", c.micro_interval_mean_s, 0.1, 10.0);
  n.get("saccade_ms_per_deg", c.saccade_ms_per_deg, 0.0, 20.0);
  n.get("saccade_base_ms", c.saccade_base_ms, 0.0, 200.0);
  n.get("head_threshold_yaw_deg", c.head_threshold_yaw_deg, 0.0, 90.0);
  n.get("head_threshold_pitch_deg", c.head_threshold_pitch_deg, 0.0, 90.0);
  n.get("head_share", c.head_share, 0.0, 1.0);
  n.get("head_time_constant_ms", c.head_time_constant_ms, 0.0, 5000.0);
  n.get("blink_shift_deg", c.blink_shift_deg, 0.0, 180.0);
  n.get("blink_shift_probability", c.blink_shift_probability, 0.0, 1.0);
  n.finish();
}

void read_idle(ConfigNode n, IdleConfig& c) {
  n.get("breathing_rate_bpm", c.breathing_rate_bpm, 4.0, 40.0);
  n.get("breathing_arousal_gain", c.breathing_arousal_gain, 0.0, 0.8);
  n.get("breathing_torso_amplitude", c.breathing_torso_amplitude, 0.0, 0.5);
  n.get("breathing_head_amplitude", c.breathing_head_amplitude, 0.0, 0.5);
  n.get("micro_amplitude", c.micro_amplitude, 0.0, 0.2);
  n.get("micro_time_constant_s", c.micro_time_constant_s, 0.05, 30.0);
  n.get("blink_rate_conversation_per_min", c.blink_rate_conversation_per_min, 0.5, 120.0);
  n.get("blink_rate_rest_per_min", c.blink_rate_rest_per_min, 0.5, 120.0);
  n.get("blink_rate_concentrating_per_min", c.blink_rate_concentrating_per_min, 0.5, 120.0);
  n.get("blink_interval_sigma", c.blink_interval_sigma, 0.0, 2.0);
  n.get("blink_min_interval_ms", c.blink_min_interval_ms, 0.0, 5000.0);
  n.get("blink_close_ms", c.blink_close_ms, 10.0, 400.0);
  n.get("blink_hold_ms", c.blink_hold_ms, 0.0, 400.0);
  n.get("blink_open_ms", c.blink_open_ms, 10.0, 400.0);
  const double length = c.blink_close_ms + c.blink_hold_ms + c.blink_open_ms;
  if (length < 100.0 || length > 400.0) n.fail("blink_open_ms", "close + hold + open must last 100–400 ms");
  n.finish();
}

}  // namespace

AnimationConfig read_animation_config(ConfigNode node) {
  AnimationConfig c;
  node.get("rig_file", c.rig_file);
  if (c.rig_file.empty()) node.fail("rig_file", "must name the rig file");
  node.get("gestures_dir", c.gestures_dir);
  node.get("tick_hz", c.tick_hz, 10, 200);
  // Read through a signed integer: ConfigNode's range check cannot represent uint64's maximum.
  long long seed = static_cast<long long>(c.seed);
  node.get("seed", seed, 0.0, 9007199254740992.0);
  c.seed = static_cast<std::uint64_t>(seed);
  node.get("realtime_priority", c.realtime_priority, 0, 99);
  read_speech(node.child("speech"), c.speech);
  read_lip_sync(node.child("lip_sync"), c.lip_sync);
  read_expression(node.child("expression"), c.expression);
  read_gestures(node.child("gestures"), c.gestures);
  read_gaze(node.child("gaze"), c.gaze);
  read_idle(node.child("idle"), c.idle);
  {
    ConfigNode t = node.child("thinking");
    t.get("backchannel_after_ms", c.thinking.backchannel_after_ms, 0.0, 10000.0);
    t.get("backchannel_category", c.thinking.backchannel_category);
    if (c.thinking.backchannel_category.empty()) t.fail("backchannel_category", "must name a gesture category");
    t.get("backchannel_intensity", c.thinking.backchannel_intensity, 0.0, 1.0);
    t.finish();
  }
  node.finish();
  return c;
}

}  // namespace nadine::animation
