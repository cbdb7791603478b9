#include "nadine/asr/asr_config.h"

#include <cstdlib>

namespace nadine::asr {

AsrConfig read_asr_config(ConfigNode n) {
  AsrConfig c;
  n.get_choice("backend", c.backend, {"pocketsphinx", "http", "text"});
  n.get("mic_id", c.mic_id, -1, 65535);
  n.get("asr_channel", c.asr_channel, -1, 31);
  n.get_choice("vad", c.vad, {"energy", "webrtc"});
  n.get("webrtc_likelihood", c.webrtc_likelihood, 0, 3);
  n.get("partial_interval_ms", c.partial_interval_ms, 0, 10000);

  ConfigNode e = n.child("energy");
  e.get("start_margin_db", c.energy.start_margin_db, 0, 60);
  e.get("continue_margin_db", c.energy.continue_margin_db, 0, 60);
  e.get("min_speech_dbfs", c.energy.min_speech_dbfs, -120, 0);
  e.get("floor_rise_db_per_s", c.energy.floor_rise_db_per_s, 0, 100);
  e.get("initial_floor_dbfs", c.energy.initial_floor_dbfs, -120, 0);
  e.get("lowest_floor_dbfs", c.energy.lowest_floor_dbfs, -120, 0);
  if (c.energy.continue_margin_db > c.energy.start_margin_db)
    e.fail("continue_margin_db", "must not exceed start_margin_db");
  e.finish();

  ConfigNode ep = n.child("endpoint");
  ep.get("frame_ms", c.endpoint.frame_ms, 10, 30);
  ep.get("onset_ms", c.endpoint.onset_ms, 10, 2000);
  ep.get("preroll_ms", c.endpoint.preroll_ms, 0, 2000);
  ep.get("end_silence_ms", c.endpoint.end_silence_ms, 100, 5000);
  ep.get("min_utterance_ms", c.endpoint.min_utterance_ms, 0, 5000);
  ep.get("max_utterance_ms", c.endpoint.max_utterance_ms, 1000, 120000);
  if (c.endpoint.frame_ms % 10 != 0) ep.fail("frame_ms", "must be 10, 20 or 30");
  EndOfTurnConfig& t = c.end_of_turn;
  ep.get_choice("mode", t.mode, {"fixed", "adaptive"});
  ep.get("speculative", t.speculative);
  ep.get("decide_after_ms", t.decide_after_ms, 20, 2000);
  ep.get("complete_silence_ms", t.complete_silence_ms, 20, 5000);
  ep.get("neutral_silence_ms", t.neutral_silence_ms, 20, 5000);
  ep.get("incomplete_silence_ms", t.incomplete_silence_ms, 20, 5000);
  ep.get("max_silence_ms", t.max_silence_ms, 100, 10000);
  if (t.decide_after_ms >= c.endpoint.end_silence_ms)
    ep.fail("decide_after_ms", "must be below end_silence_ms (" + std::to_string(c.endpoint.end_silence_ms) + ")");
  if (t.complete_silence_ms < t.decide_after_ms) ep.fail("complete_silence_ms", "must not be below decide_after_ms");
  if (t.neutral_silence_ms < t.complete_silence_ms) ep.fail("neutral_silence_ms", "must not be below complete_silence_ms");
  if (t.incomplete_silence_ms < t.neutral_silence_ms)
    ep.fail("incomplete_silence_ms", "must not be below neutral_silence_ms");
  if (t.max_silence_ms < t.incomplete_silence_ms) ep.fail("max_silence_ms", "must not be below incomplete_silence_ms");
  ConfigNode rate = ep.child("rate");
  rate.get("reference_syllables_per_s", t.reference_syllables_per_s, 0.5, 20);
  rate.get("min_factor", t.min_rate_factor, 0.1, 1);
  rate.get("max_factor", t.max_rate_factor, 1, 10);
  rate.get("smoothing", t.rate_smoothing, 0, 1);
  rate.finish();
  ConfigNode pitch = ep.child("pitch");
  pitch.get("min_hz", t.pitch.min_hz, 40, 400);
  pitch.get("max_hz", t.pitch.max_hz, 80, 1000);
  pitch.get("yin_threshold", t.pitch.yin_threshold, 0.01, 0.5);
  pitch.get("window_ms", t.pitch.window_ms, 60, 2000);
  pitch.get("min_voiced_ms", t.pitch.min_voiced_ms, 20, 2000);
  pitch.get("falling_st_per_s", t.pitch.falling_st_per_s, -100, 0);
  pitch.get("rising_st_per_s", t.pitch.rising_st_per_s, 0, 100);
  if (t.pitch.max_hz <= t.pitch.min_hz) pitch.fail("max_hz", "must be above min_hz");
  if (t.pitch.min_voiced_ms > t.pitch.window_ms) pitch.fail("min_voiced_ms", "must not exceed window_ms");
  pitch.finish();
  ep.finish();

  ConfigNode sv = n.child("self_voice");
  sv.get("enabled", c.self_voice.enabled);
  sv.get("tail_ms", c.self_voice.tail_ms, 0, 5000);
  sv.get("lead_ms", c.self_voice.lead_ms, 0, 2000);
  sv.get("max_gate_ms", c.self_voice.max_gate_ms, 1000, 600000);
  sv.get("barge_in_margin_db", c.self_voice.barge_in_margin_db, 0, 60);
  sv.finish();

  ConfigNode ec = n.child("echo_cancel");
  ec.get_choice("mode", c.echo_cancel.mode, {"auto", "on", "off"});
  ec.get_choice("suppression", c.echo_cancel.suppression, {"low", "moderate", "high"});
  ec.get_choice("align", c.echo_cancel.align, {"stamps", "arrival"});
  ec.get("stream_delay_ms", c.echo_cancel.stream_delay_ms, 0, 500);
  ec.get("delay_agnostic", c.echo_cancel.delay_agnostic);
  ec.get("extended_filter", c.echo_cancel.extended_filter);
  ec.get("max_far_end_ms", c.echo_cancel.max_far_end_ms, 100, 10000);
  ec.get("far_end_active_dbfs", c.echo_cancel.far_end_active_dbfs, -120, 0);
  ec.get("min_erle_db", c.echo_cancel.min_erle_db, 0, 60);
  if (c.echo_cancel.mode == "on" && !echo_cancellation_available())
    ec.fail("mode", "is 'on' but this build has no echo canceller (install libwebrtc-audio-processing-dev and "
                    "re-run cmake, or use auto/off)");
  ec.finish();

  ConfigNode d = n.child("direction");
  d.get("enabled", c.direction.enabled);
  d.get("left_channel", c.direction.left_channel, 0, 31);
  d.get("right_channel", c.direction.right_channel, 0, 31);
  d.get("mic_spacing_m", c.direction.mic_spacing_m, 0.01, 2.0);
  d.get("speed_of_sound_m_s", c.direction.speed_of_sound_m_s, 300, 400);
  d.get("min_hz", c.direction.min_hz, 0, 20000);
  d.get("max_hz", c.direction.max_hz, 100, 24000);
  d.get("interpolation", c.direction.interpolation, 1, 32);
  d.get("min_peak_ratio", c.direction.min_peak_ratio, 0, 1000);
  d.get("offset_deg", c.direction.offset_deg, -180, 180);
  d.get("flip", c.direction.flip);
  if (c.direction.left_channel == c.direction.right_channel) d.fail("right_channel", "must differ from left_channel");
  if (c.direction.min_hz >= c.direction.max_hz) d.fail("max_hz", "must be above min_hz");
  d.finish();

  ConfigNode a = n.child("attribution");
  a.get("bearing_tolerance_deg", c.attribution.bearing_tolerance_deg, 0, 180);
  a.get("faces_timeout_ms", c.attribution.faces_timeout_ms, 0, 60000);
  a.get("unseen_speaker_id", c.attribution.unseen_speaker_id);
  a.finish();

  ConfigNode ps = n.child("pocketsphinx");
  ps.get("model_dir", c.pocketsphinx.model_dir);
  ps.get("hmm", c.pocketsphinx.hmm);
  ps.get("lm", c.pocketsphinx.lm);
  ps.get("dict", c.pocketsphinx.dict);
  ps.get("jsgf", c.pocketsphinx.jsgf);
  ps.get("extra_dict", c.pocketsphinx.extra_dict);
  ps.get("fwdflat", c.pocketsphinx.fwdflat);
  ps.finish();

  ConfigNode h = n.child("http");
  h.get("url", c.http.url);
  h.get("api_key_env", c.http.api_key_env);
  h.get("model", c.http.model);
  h.get("language", c.http.language);
  h.get("prompt", c.http.prompt);
  h.get_choice("response_format", c.http.response_format, {"json", "verbose_json", "text"});
  h.get("timeout_ms", c.http.timeout_ms, 100, 120000);
  h.get("connect_timeout_ms", c.http.connect_timeout_ms, 10, 60000);
  h.get_choice("fallback", c.http.fallback, {"pocketsphinx", "none"});
  h.get("fallback_confidence", c.http.fallback_confidence, 0, 1);
  if (c.http.url.empty()) {
    const char* env = std::getenv("NADINE_ASR_URL");
    c.http.url = env && *env ? env : "http://127.0.0.1:8080";
  }
  if (c.http.url.rfind("http://", 0) != 0 && c.http.url.rfind("https://", 0) != 0)
    h.fail("url", "'" + c.http.url + "' is not an http(s) URL");
  h.finish();

  n.finish();
  return c;
}

}  // namespace nadine::asr
