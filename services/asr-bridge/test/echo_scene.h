#pragma once
// A room for echo-cancellation tests: the robot's flite voice played (the far end, as
// animation-engine sends it on speech/audio_out) and heard back by the microphone delayed and
// attenuated, over room noise, optionally with a user sentence on top (barge-in).
#include <catch2/catch.hpp>

#include <filesystem>
#include <functional>

#include "test_audio.h"

namespace nadine::asr::test {

inline bool have_models() { return std::filesystem::exists("/usr/share/pocketsphinx/model/en-us/en-us.lm.bin"); }

// The robot talks (7 s); the user says the other sentence over it.
inline const std::string kRobotLine =
    "Nice to meet you Peter. I am Nadine, a social robot. I can talk with you and remember your name";
inline const std::string kUserLine = "You are a good robot";

constexpr std::uint32_t kFarRate = 22050;  // animation-engine's speech/audio_out rate
constexpr std::size_t kChunk = 320;        // 20 ms at 16 kHz
constexpr double kEchoGain = 0.7;          // the echo is ~9 dB below the user's voice
constexpr double kEchoDelayS = 0.030;      // loudspeaker to microphone (sensor-gateway's simulated room)
constexpr std::size_t kPrebufferChunks = 3;  // far-end chunks arrive 60 ms before they play

// The robot's voice at 16 kHz (flite "rms"), with silence before and after.
struct Scene {
  std::vector<float> far16;      // what the robot plays, 16 kHz
  std::vector<std::int16_t> mic; // what the microphone hears
  std::vector<bool> echo_only;   // per 10 ms frame: the robot is audible and the user is silent
  double robot_start = 0, robot_end = 0;
  double user_start = -1, user_end = -1;
};

inline audio::PcmAudio speech(const std::string& text, const std::string& voice) {
  auto s = flite_speech(text, voice);
  REQUIRE(s.has_value());
  return *s;
}

// `robot` starts at 1.0 s; `user` (if any) is added to the microphone at `user_at` seconds.
inline Scene make_scene(const audio::PcmAudio& robot, const audio::PcmAudio* user, double user_at, std::uint32_t seed = 5) {
  Scene sc;
  const std::size_t lead = 16000;  // 1 s of room before the robot talks
  const std::size_t total = lead + robot.samples.size() + 16000 * 3 +
                            (user ? static_cast<std::size_t>(user_at * 16000) + user->samples.size() : 0);
  sc.far16.assign(total, 0.0f);
  for (std::size_t i = 0; i < robot.samples.size(); ++i) sc.far16[lead + i] = robot.samples[i];
  sc.robot_start = 1.0;
  sc.robot_end = 1.0 + robot.seconds();
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 32768.0 * std::pow(10.0, -60.0 / 20.0));
  std::vector<double> mic(total, 0.0);
  const auto delay = static_cast<std::size_t>(kEchoDelayS * 16000);
  for (std::size_t i = 0; i < total; ++i) {
    mic[i] = noise(rng);
    if (i >= delay) mic[i] += kEchoGain * sc.far16[i - delay];
  }
  std::vector<bool> user_on(total, false);
  if (user) {
    const auto at = static_cast<std::size_t>(user_at * 16000);
    for (std::size_t i = 0; i < user->samples.size() && at + i < total; ++i) {
      mic[at + i] += user->samples[i];
      user_on[at + i] = true;
    }
    sc.user_start = user_at;
    sc.user_end = user_at + user->seconds();
  }
  sc.mic.resize(total);
  for (std::size_t i = 0; i < total; ++i) sc.mic[i] = static_cast<std::int16_t>(std::clamp(std::lround(mic[i]), -32768L, 32767L));
  for (std::size_t f = 0; f + 160 <= total; f += 160) {
    std::vector<float> far(sc.far16.begin() + static_cast<long>(f), sc.far16.begin() + static_cast<long>(f + 160));
    bool user_here = false;
    for (std::size_t i = f; i < f + 160; ++i) user_here = user_here || user_on[i];
    sc.echo_only.push_back(frame_dbfs(far.data(), far.size()) > -50 && !user_here);
  }
  return sc;
}

// The far end as animation-engine sends it: 22.05 kHz mono, 20 ms (441-sample) chunks, only while
// the robot speaks (from robot_start, whole chunks to robot_end).
inline std::vector<audio::AudioChunk> far_chunks(const Scene& sc) {
  Resampler up(16000, kFarRate);
  std::vector<float> out;
  const auto from = static_cast<std::size_t>(sc.robot_start * 16000);
  const auto to = std::min(sc.far16.size(), static_cast<std::size_t>(sc.robot_end * 16000) + kChunk);
  up.process(sc.far16.data() + from, to - from, out);
  std::vector<audio::AudioChunk> chunks;
  const std::size_t per = kFarRate / 50;
  for (std::size_t at = 0; at + per <= out.size(); at += per) {
    audio::AudioChunk c;
    c.mic_id = 0;
    c.seq = chunks.size();
    c.stamp = millis(std::llround(sc.robot_start * 1000)) + static_cast<Nanos>(chunks.size()) * millis(20);  // play time
    c.sample_rate = kFarRate;
    c.channels = 1;
    for (std::size_t i = 0; i < per; ++i)
      c.samples.push_back(static_cast<std::int16_t>(std::clamp(std::lround(out[at + i]), -32768L, 32767L)));
    chunks.push_back(std::move(c));
  }
  return chunks;
}

// Microphone chunks into `pipeline`, each after the far-end chunks that play up to
// `kPrebufferChunks` later (animation-engine hands them out 60 ms before their play time).
inline void feed_far_until(std::size_t mic_chunk, const Scene& sc, const std::vector<audio::AudioChunk>& far,
                    std::size_t& next_far, const std::function<void(const audio::AudioChunk&)>& feed) {
  const auto first = static_cast<std::size_t>(std::lround(sc.robot_start * 50));
  while (next_far < far.size() && first + next_far <= mic_chunk + kPrebufferChunks) feed(far[next_far++]);
}

// `robot_events`: speech/robot_speech started/finished at the robot's start/end (chunk-rounded).
inline Run play_scene(AsrPipeline& pipeline, const Scene& sc, bool robot_events) {
  const auto far = far_chunks(sc);
  Run run;
  std::size_t next_far = 0;
  const auto started = static_cast<std::size_t>(std::lround(sc.robot_start * 50));
  const auto finished = static_cast<std::size_t>(std::lround(sc.robot_end * 50)) + 1;
  for (std::size_t k = 0; (k + 1) * kChunk <= sc.mic.size(); ++k) {
    feed_far_until(k, sc, far, next_far, [&](const audio::AudioChunk& c) { pipeline.on_far_end(c); });
    const Nanos t = static_cast<Nanos>(k) * millis(20);
    if (robot_events && k == started) collect(pipeline.on_robot_speech(RobotSpeechState::kStarted), run, t);
    if (robot_events && k == finished) collect(pipeline.on_robot_speech(RobotSpeechState::kFinished), run, t);
    audio::AudioChunk c;
    c.mic_id = 0;
    c.seq = k;
    c.stamp = t;
    c.sample_rate = 16000;
    c.channels = 1;
    c.samples.assign(sc.mic.begin() + static_cast<long>(k * kChunk), sc.mic.begin() + static_cast<long>((k + 1) * kChunk));
    collect(pipeline.on_audio(c), run, t + millis(20));
  }
  collect(pipeline.flush(), run, pipeline.audio_time());
  return run;
}

}  // namespace nadine::asr::test
