#include <catch2/catch.hpp>

#include <cstdlib>

#include "nadine/asr/asr_config.h"

using namespace nadine;
using namespace nadine::asr;

TEST_CASE("the service's config.yaml reads and equals the built-in defaults", "[config]") {
  auto root = ConfigNode::load_file(std::string(NADINE_SOURCE_DIR) + "/services/asr-bridge/config.yaml", false);
  const AsrConfig c = read_asr_config(root.child("asr"));
  const AsrConfig d;
  CHECK(c.backend == d.backend);
  CHECK(c.endpoint.end_silence_ms == 600);
  CHECK(c.endpoint.preroll_ms == d.endpoint.preroll_ms);
  CHECK(c.energy.start_margin_db == d.energy.start_margin_db);
  CHECK(c.self_voice.tail_ms == d.self_voice.tail_ms);
  CHECK(c.direction.mic_spacing_m == d.direction.mic_spacing_m);
  CHECK(c.direction.min_peak_ratio == d.direction.min_peak_ratio);
  CHECK(c.attribution.bearing_tolerance_deg == d.attribution.bearing_tolerance_deg);
  CHECK(c.pocketsphinx.model_dir == d.pocketsphinx.model_dir);
  CHECK(c.http.timeout_ms == d.http.timeout_ms);
  CHECK(c.http.fallback == "pocketsphinx");
  CHECK(c.partial_interval_ms == d.partial_interval_ms);
  CHECK(c.self_voice.barge_in_margin_db == d.self_voice.barge_in_margin_db);
  CHECK(c.echo_cancel.mode == d.echo_cancel.mode);
  CHECK(c.echo_cancel.suppression == d.echo_cancel.suppression);
  CHECK(c.echo_cancel.align == d.echo_cancel.align);
  CHECK(c.echo_cancel.stream_delay_ms == d.echo_cancel.stream_delay_ms);
  CHECK(c.echo_cancel.delay_agnostic == d.echo_cancel.delay_agnostic);
  CHECK(c.echo_cancel.extended_filter == d.echo_cancel.extended_filter);
  CHECK(c.echo_cancel.max_far_end_ms == d.echo_cancel.max_far_end_ms);
  CHECK(c.echo_cancel.far_end_active_dbfs == d.echo_cancel.far_end_active_dbfs);
  CHECK(c.echo_cancel.min_erle_db == d.echo_cancel.min_erle_db);
}

TEST_CASE("bad asr config values are rejected with the key named", "[config]") {
  auto bad = [](const std::string& yaml) {
    auto root = ConfigNode::parse(yaml);
    return read_asr_config(root.child("asr"));
  };
  CHECK_THROWS_WITH(bad("asr:\n  backend: google\n"), Catch::Contains("asr.backend"));
  CHECK_THROWS_WITH(bad("asr:\n  endpoint:\n    end_silence_ms: 50\n"), Catch::Contains("out of range"));
  CHECK_THROWS_WITH(bad("asr:\n  endpoint:\n    frame_ms: 25\n"), Catch::Contains("10, 20 or 30"));
  CHECK_THROWS_WITH(bad("asr:\n  direction:\n    right_channel: 0\n"), Catch::Contains("differ"));
  CHECK_THROWS_WITH(bad("asr:\n  http:\n    url: ftp://x\n"), Catch::Contains("not an http"));
  CHECK_THROWS_WITH(bad("asr:\n  endpoint:\n    silence: 3\n"), Catch::Contains("unknown key"));
  CHECK_THROWS_WITH(bad("asr:\n  colour: 3\n"), Catch::Contains("unknown key"));
}

TEST_CASE("bad echo_cancel and barge-in values are rejected with the key named", "[config][aec]") {
  auto bad = [](const std::string& yaml) {
    auto root = ConfigNode::parse(yaml);
    return read_asr_config(root.child("asr"));
  };
  CHECK_THROWS_WITH(bad("asr:\n  echo_cancel:\n    mode: maybe\n"), Catch::Contains("asr.echo_cancel.mode"));
  CHECK_THROWS_WITH(bad("asr:\n  echo_cancel:\n    suppression: max\n"),
                    Catch::Contains("asr.echo_cancel.suppression"));
  CHECK_THROWS_WITH(bad("asr:\n  echo_cancel:\n    max_far_end_ms: 20\n"),
                    Catch::Contains("asr.echo_cancel.max_far_end_ms"));
  CHECK_THROWS_WITH(bad("asr:\n  echo_cancel:\n    stream_delay_ms: -5\n"),
                    Catch::Contains("asr.echo_cancel.stream_delay_ms"));
  CHECK_THROWS_WITH(bad("asr:\n  echo_cancel:\n    tail: 3\n"), Catch::Contains("unknown key"));
  CHECK_THROWS_WITH(bad("asr:\n  self_voice:\n    barge_in_margin_db: 99\n"),
                    Catch::Contains("asr.self_voice.barge_in_margin_db"));
  // "on" needs the canceller in this build; "auto" follows the build; "off" is always accepted.
  const AsrConfig off = bad("asr:\n  echo_cancel:\n    mode: off\n");
  CHECK_FALSE(echo_cancellation_wanted(off.echo_cancel));
  CHECK(echo_cancellation_wanted(AsrConfig{}.echo_cancel) == echo_cancellation_available());
  if (echo_cancellation_available()) {
    CHECK(bad("asr:\n  echo_cancel:\n    mode: on\n").echo_cancel.mode == "on");
  } else {
    CHECK_THROWS_WITH(bad("asr:\n  echo_cancel:\n    mode: on\n"), Catch::Contains("libwebrtc-audio-processing-dev"));
  }
}

TEST_CASE("NADINE_ASR_URL fills an empty http.url", "[config]") {
  ::setenv("NADINE_ASR_URL", "http://127.0.0.1:9999", 1);
  auto root = ConfigNode::parse("asr:\n  backend: http\n");
  const AsrConfig c = read_asr_config(root.child("asr"));
  ::unsetenv("NADINE_ASR_URL");
  CHECK(c.http.url == "http://127.0.0.1:9999");
  auto explicit_url = ConfigNode::parse("asr:\n  http:\n    url: http://127.0.0.1:1/\n");
  CHECK(read_asr_config(explicit_url.child("asr")).http.url == "http://127.0.0.1:1/");
  CHECK(transcription_endpoint("http://h:1/") == "http://h:1/v1/audio/transcriptions");
  CHECK(transcription_endpoint("https://api.openai.com/v1") == "https://api.openai.com/v1/audio/transcriptions");
}
