// Echo cancellation (WebRTC AEC): the robot's flite voice as the far end, the microphone a
// delayed, attenuated copy of it plus room noise (and, for barge-in, a user sentence on top).
// Everything is sample-exact on audio time: far-end chunks are handed over a fixed "prebuffer"
// ahead of the microphone chunk that plays at the same time, as animation-engine does.
#include <catch2/catch.hpp>

#include <filesystem>
#include <functional>
#include <iostream>

#include "nadine/asr/echo_canceller.h"
#include "nadine/asr/word_error_rate.h"
#include "echo_scene.h"
#include "test_audio.h"

using namespace nadine;
using namespace nadine::asr;
using namespace nadine::asr::test;

namespace {

std::unique_ptr<AsrPipeline> make_pipeline(bool aec, bool gate, const std::string& backend = "pocketsphinx") {
  AsrConfig c;
  c.backend = backend;
  c.partial_interval_ms = 0;
  c.echo_cancel.mode = aec ? "on" : "off";
  c.self_voice.enabled = gate;
  auto made = AsrPipeline::create(c, aec ? "aec" : "raw");
  REQUIRE(made.ok());
  return std::move(made).value();
}

std::string texts(const Run& run) {
  std::string all;
  for (const auto& u : run.finals) all += (all.empty() ? "" : " | ") + u.text;
  return all;
}


}  // namespace

TEST_CASE("echo canceller: ERLE on the robot's voice, and no self-transcription with the gate off", "[aec]") {
  if (!echo_cancellation_available()) {
    WARN("skipped: built without webrtc-audio-processing");
    return;
  }
  if (!have_flite() || !have_models()) {
    WARN("skipped: flite, sox or pocketsphinx-en-us is not installed");
    return;
  }
  const auto robot = speech(kRobotLine, "rms");
  const Scene sc = make_scene(robot, nullptr, 0);

  // The canceller alone, frame by frame: ERLE over echo-only frames after the first 2 s of robot speech.
  auto made = EchoCanceller::create(EchoCancelConfig{});
  REQUIRE(made.ok());
  EchoCanceller& aec = **made;
  const auto far = far_chunks(sc);
  std::vector<float> cleaned(sc.mic.begin(), sc.mic.end());
  std::size_t next_far = 0;
  std::optional<double> converged_at;
  for (std::size_t k = 0; (k + 1) * kChunk <= cleaned.size(); ++k) {
    feed_far_until(k, sc, far, next_far, [&](const audio::AudioChunk& c) { aec.on_far_end(c); });
    aec.process(cleaned.data() + k * kChunk, kChunk, static_cast<Nanos>(k) * millis(20));
    if (aec.converged() && !converged_at) converged_at = (k + 1) * 0.02 - sc.robot_start;
  }
  // Convergence (barge-in allowed) needs at least 1 s of the robot's voice.
  REQUIRE(converged_at.has_value());
  std::cout << "converged " << *converged_at << " s after the robot started\n";
  CHECK(*converged_at >= 1.0);
  CHECK(*converged_at < 3.0);
  double in = 0, out = 0;
  const auto converged = static_cast<std::size_t>((sc.robot_start + 2.0) * 100);
  for (std::size_t f = converged; f < sc.echo_only.size() && (f + 1) * 160 <= cleaned.size(); ++f) {
    if (!sc.echo_only[f]) continue;
    for (std::size_t i = f * 160; i < (f + 1) * 160; ++i) {
      in += static_cast<double>(sc.mic[i]) * sc.mic[i];
      out += static_cast<double>(cleaned[i]) * cleaned[i];
    }
  }
  const double erle = 10 * std::log10(in / std::max(out, 1.0));
  const auto stats = aec.stats();
  std::cout << "AEC echo only: ERLE after 2 s " << erle << " dB, whole run " << stats.erle_db().value_or(-1)
            << " dB, webrtc " << stats.webrtc_erle_db.value_or(-999) << " dB, delay "
            << stats.webrtc_delay_ms.value_or(-1) << " ms; frames " << stats.frames << ", far " << stats.far_end_frames
            << ", silent " << stats.silent_far_frames << ", dropped " << stats.dropped_far_frames << "\n";
  // Measured 38.7 dB after 2 s, 36.8 dB over the whole robot sentence (WebRTC: 44 dB), Debian 12.
  CHECK(erle >= 30.0);
  CHECK(stats.erle_db().value_or(0) >= 25.0);
  CHECK(stats.dropped_far_frames == 0);
  CHECK(stats.errors == 0);

  // Through the pipeline with pocketsphinx, gate off: the echo is transcribed without the canceller only.
  auto raw = make_pipeline(false, false);
  const Run heard_raw = play_scene(*raw, sc, false);
  auto clean = make_pipeline(true, false);
  const Run heard_clean = play_scene(*clean, sc, false);
  std::cout << "gate off, no AEC: \"" << texts(heard_raw) << "\"\ngate off, AEC: \"" << texts(heard_clean) << "\" ("
            << heard_clean.activity.size() << " voice-activity events)\n";
  CHECK_FALSE(heard_raw.finals.empty());
  CHECK(heard_clean.finals.empty());
}

TEST_CASE("echo canceller: a user talking over the robot is transcribed (barge-in), gated without it", "[aec]") {
  if (!echo_cancellation_available()) {
    WARN("skipped: built without webrtc-audio-processing");
    return;
  }
  if (!have_flite() || !have_models()) {
    WARN("skipped: flite, sox or pocketsphinx-en-us is not installed");
    return;
  }
  const auto robot = speech(kRobotLine, "rms");
  const auto user = speech(kUserLine, "slt");
  const double user_at = 1.0 + 4.0;  // 4 s into the robot's sentence  // 3 s into the robot's sentence
  const Scene sc = make_scene(robot, &user, user_at);
  REQUIRE(sc.user_end < sc.robot_end);  // entirely over the robot's voice

  auto gated = make_pipeline(false, true);
  const Run without = play_scene(*gated, sc, true);
  auto aec = make_pipeline(true, true);
  const Run with = play_scene(*aec, sc, true);
  std::cout << "barge-in, gate only: \"" << texts(without) << "\"\nbarge-in, gate + AEC: \"" << texts(with) << "\"\n";
  CHECK(without.finals.empty());
  REQUIRE(with.finals.size() == 1);
  const WordErrors e = word_errors(kUserLine, with.finals[0].text);
  std::cout << "barge-in WER " << e.edits << "/" << e.reference_words << "\n";
  // Measured "you aren't a robot" (2 edits): WebRTC's suppressor also dims the user while the robot
  // talks. Without the canceller the sentence is gated away entirely.
  CHECK(e.edits <= 2);
  CHECK(with.finals[0].text.find("robot") != std::string::npos);
  CHECK(to_seconds(with.finals[0].start) == Approx(user_at).margin(0.4));
  CHECK(aec->stats().barge_in_turns == 1);
  CHECK(aec->stats().far_end_chunks > 0);
}

namespace {

audio::AudioChunk far_chunk(Nanos stamp, std::uint32_t rate, std::uint16_t channels, std::int16_t value) {
  audio::AudioChunk c;
  c.stamp = stamp;
  c.sample_rate = rate;
  c.channels = channels;
  c.samples.assign(static_cast<std::size_t>(rate / 50) * channels, value);
  return c;
}

}  // namespace

TEST_CASE("echo canceller: after the robot paused, its next answer must converge again", "[aec]") {
  if (!echo_cancellation_available()) {
    WARN("skipped: built without webrtc-audio-processing");
    return;
  }
  if (!have_flite()) {
    WARN("skipped: flite or sox is not installed");
    return;
  }
  // The robot's line twice on one canceller, 3 s of room between them (the scene's tail).
  const Scene sc = make_scene(speech(kRobotLine, "rms"), nullptr, 0);
  const auto far = far_chunks(sc);
  auto made = EchoCanceller::create(EchoCancelConfig{});
  REQUIRE(made.ok());
  EchoCanceller& aec = **made;
  const std::size_t chunks = sc.mic.size() / kChunk;
  std::optional<double> first_at, second_at;
  bool converged_before_pause_ended = false;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<float> mic(sc.mic.begin(), sc.mic.end());
    std::size_t next_far = 0;
    const Nanos offset = static_cast<Nanos>(pass) * static_cast<Nanos>(chunks) * millis(20);
    for (std::size_t k = 0; k < chunks; ++k) {
      feed_far_until(k, sc, far, next_far, [&](audio::AudioChunk c) {
        c.stamp += offset;
        aec.on_far_end(c);
      });
      aec.process(mic.data() + k * kChunk, kChunk, offset + static_cast<Nanos>(k) * millis(20));
      const double t = (k + 1) * 0.02 - sc.robot_start;
      auto& at = pass == 0 ? first_at : second_at;
      if (aec.converged() && !at) at = t;
      // Half a second into the pause the first answer's convergence still holds.
      if (pass == 0 && t > sc.robot_end - sc.robot_start + 0.5 && t < sc.robot_end - sc.robot_start + 0.6)
        converged_before_pause_ended = aec.converged();
    }
    // 3 s of silence after the line: barge-in is no longer trusted to the canceller.
    CHECK_FALSE(aec.converged());
  }
  REQUIRE(first_at.has_value());
  REQUIRE(second_at.has_value());
  CHECK(converged_before_pause_ended);
  // Again only after at least a second of the robot's voice.
  CHECK(*second_at >= 1.0);
}

TEST_CASE("echo canceller: far-end frames are fed by play time, silence when the robot is quiet", "[aec]") {
  if (!echo_cancellation_available()) {
    WARN("skipped: built without webrtc-audio-processing");
    return;
  }
  auto made = EchoCanceller::create(EchoCancelConfig{});
  REQUIRE(made.ok());
  EchoCanceller& aec = **made;
  std::vector<float> mic(160 * 10, 0.0f);
  // 48 kHz stereo far end playing from 100 ms to 140 ms: two 20 ms chunks = four 10 ms frames.
  aec.on_far_end(far_chunk(millis(100), 48000, 2, 1000));
  aec.on_far_end(far_chunk(millis(120), 48000, 2, 1000));
  CHECK(aec.queued_far_frames() >= 3);  // the resampler holds back a few samples
  aec.process(mic.data(), 160 * 10, 0);  // 0..100 ms: before the robot plays
  auto s = aec.stats();
  CHECK(s.frames == 10);
  CHECK(s.silent_far_frames == 10);
  CHECK(s.far_end_frames == 0);
  aec.process(mic.data(), 160 * 4, millis(100));  // 100..140 ms: the robot's frames
  s = aec.stats();
  CHECK(s.far_end_frames == 4);
  CHECK(s.dropped_far_frames == 0);
  CHECK(aec.far_end_active());
}

TEST_CASE("echo canceller: late far-end audio and an overfull queue are dropped and counted", "[aec]") {
  if (!echo_cancellation_available()) {
    WARN("skipped: built without webrtc-audio-processing");
    return;
  }
  EchoCancelConfig c;
  c.max_far_end_ms = 100;
  auto made = EchoCanceller::create(c);
  REQUIRE(made.ok());
  EchoCanceller& aec = **made;
  std::vector<float> mic(160, 0.0f);
  // 400 ms of robot audio arrive at once: only the newest 100 ms are kept.
  for (int k = 0; k < 20; ++k) aec.on_far_end(far_chunk(millis(1000 + 20 * k), 16000, 1, 500));
  CHECK(aec.queued_far_frames() == 10);
  CHECK(aec.stats().dropped_far_frames == 30);
  // The microphone is already at 1.35 s: the frames of 1.30..1.35 s came too late to meet their echo.
  aec.process(mic.data(), 160, millis(1350));
  const auto s = aec.stats();
  CHECK(s.dropped_far_frames == 35);
  CHECK(s.far_end_frames == 1);
  CHECK(aec.queued_far_frames() == 4);
}

TEST_CASE("echo canceller: arrival order feeds the oldest queued frame whatever its stamp", "[aec]") {
  if (!echo_cancellation_available()) {
    WARN("skipped: built without webrtc-audio-processing");
    return;
  }
  EchoCancelConfig c;
  c.align = "arrival";
  auto made = EchoCanceller::create(c);
  REQUIRE(made.ok());
  EchoCanceller& aec = **made;
  std::vector<float> mic(160 * 6, 0.0f);
  aec.on_far_end(far_chunk(millis(5'000'000), 16000, 1, 800));  // another host's clock
  aec.on_far_end(far_chunk(millis(5'000'020), 16000, 1, 800));
  aec.process(mic.data(), 160 * 6, 0);
  const auto s = aec.stats();
  CHECK(s.far_end_frames == 4);  // 640 samples at the same rate: four frames
  CHECK(s.silent_far_frames == 2);
  aec.skip_far_end(millis(100));
  CHECK(aec.queued_far_frames() == 0);
}

TEST_CASE("with a canceller but no far-end audio, the robot's voice is still gated", "[aec]") {
  if (!echo_cancellation_available()) {
    WARN("skipped: built without webrtc-audio-processing");
    return;
  }
  if (!have_flite() || !have_models()) {
    WARN("skipped: flite, sox or pocketsphinx-en-us is not installed");
    return;
  }
  // speech/robot_speech says the robot talks, but speech/audio_out never arrives: nothing to
  // cancel, so the barge-in threshold must not let the (uncancelled) echo through.
  const auto robot = speech(kRobotLine, "rms");
  Scene sc = make_scene(robot, nullptr, 0);
  auto aec = make_pipeline(true, true);
  Run run;
  const auto started = static_cast<std::size_t>(std::lround(sc.robot_start * 50));
  const auto finished = static_cast<std::size_t>(std::lround(sc.robot_end * 50)) + 1;
  for (std::size_t k = 0; (k + 1) * kChunk <= sc.mic.size(); ++k) {
    const Nanos t = static_cast<Nanos>(k) * millis(20);
    if (k == started) collect(aec->on_robot_speech(RobotSpeechState::kStarted), run, t);
    if (k == finished) collect(aec->on_robot_speech(RobotSpeechState::kFinished), run, t);
    audio::AudioChunk c;
    c.seq = k;
    c.stamp = t;
    c.samples.assign(sc.mic.begin() + static_cast<long>(k * kChunk), sc.mic.begin() + static_cast<long>((k + 1) * kChunk));
    collect(aec->on_audio(c), run, t + millis(20));
  }
  collect(aec->flush(), run, aec->audio_time());
  CHECK(run.finals.empty());
  CHECK(run.activity.empty());
  CHECK(aec->stats().gated_chunks > 200);
}

TEST_CASE("a pipeline without a canceller ignores far-end audio and keeps gating", "[aec]") {
  AsrConfig c;
  c.partial_interval_ms = 0;
  AsrPipeline p(c, std::make_unique<RecordingBackend>(), std::make_unique<EnergyVad>(c.energy, 16000), "x");
  CHECK(p.echo_canceller() == nullptr);
  p.on_far_end(far_chunk(0, 22050, 1, 100));
  CHECK(p.stats().far_end_chunks == 0);
}
