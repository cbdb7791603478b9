// The robot does not hear itself: audio during speech/robot_speech "started".."finished" (+ tail)
// opens no turn, and reaches no recogniser.
#include <catch2/catch.hpp>

#include "test_audio.h"

using namespace nadine;
using namespace nadine::asr;
using namespace nadine::asr::test;

namespace {

audio::PcmAudio loud_between(double total, double s, double e) {
  std::mt19937 rng(2);
  audio::PcmAudio a;
  a.format = {16000, 1};
  append_noise(a, total, -70, rng);
  std::normal_distribution<double> loud(0.0, 3000.0);
  for (auto i = static_cast<std::size_t>(s * 16000); i < static_cast<std::size_t>(e * 16000); ++i)
    a.samples[i] = static_cast<std::int16_t>(loud(rng));
  return a;
}

struct Rig {
  AsrConfig config;
  RecordingBackend* backend;
  std::unique_ptr<AsrPipeline> pipeline;
  Rig() {
    config.partial_interval_ms = 0;
    auto b = std::make_unique<RecordingBackend>("heard");
    backend = b.get();
    pipeline = std::make_unique<AsrPipeline>(config, std::move(b), std::make_unique<EnergyVad>(config.energy, 16000),
                                             "sv");
  }
};

// Sends robot-speech states when the audio reaches the given times (seconds).
auto robot_says(double started, double finished, AsrPipeline& p) {
  return [=, &p](const audio::AudioChunk& c, Run& run) {
    const Nanos t = c.stamp;
    if (t == millis(std::llround(started * 1000))) collect(p.on_robot_speech(RobotSpeechState::kStarted), run, t);
    if (t == millis(std::llround(finished * 1000))) collect(p.on_robot_speech(RobotSpeechState::kFinished), run, t);
  };
}

}  // namespace

TEST_CASE("speech while the robot talks is not transcribed", "[self_voice]") {
  Rig rig;
  const Run run = play(*rig.pipeline, loud_between(4.0, 1.0, 2.0), robot_says(0.9, 2.0, *rig.pipeline));
  CHECK(run.finals.empty());
  CHECK(run.activity.empty());
  CHECK(rig.backend->begun == 0);
  CHECK(rig.pipeline->stats().gated_chunks >= 55);  // 1.1 s + 300 ms tail
}

TEST_CASE("the robot's flite voice is not transcribed, the user's afterwards is", "[self_voice]") {
  if (!have_flite()) {
    WARN("skipped: flite or sox is not installed");
    return;
  }
  auto robot = flite_speech("Hello, I am Nadine. How can I help you", "awb");
  auto user = flite_speech("What is the weather like");
  REQUIRE(robot.has_value());
  REQUIRE(user.has_value());
  audio::PcmAudio a;
  a.format = {16000, 1};
  append_silence(a, 0.5);
  append(a, *robot);          // 0.5 s .. robot end
  const double robot_end = a.seconds();
  append_silence(a, 1.0);
  const double user_start = a.seconds();
  append(a, *user);
  append_silence(a, 1.0);
  Rig rig;
  const double started = 0.48, finished = std::floor(robot_end * 50) / 50;  // chunk boundaries
  const Run run = play(*rig.pipeline, a, robot_says(started, finished, *rig.pipeline));
  REQUIRE(run.finals.size() == 1);
  CHECK(rig.backend->begun == 1);
  CHECK(to_seconds(run.finals[0].start) >= user_start - 0.03);
}

TEST_CASE("a turn opened just before a late 'started' was the robot's voice and is dropped", "[self_voice]") {
  Rig rig;
  // The loud part begins at 1.0 s; onset at 1.1 s; "started" only arrives at 1.2 s.
  const Run run = play(*rig.pipeline, loud_between(4.0, 1.0, 2.5), robot_says(1.2, 2.5, *rig.pipeline));
  CHECK(run.finals.empty());
  CHECK(rig.pipeline->stats().self_voice == 1);
  CHECK(rig.backend->cancelled == 1);
  REQUIRE(run.activity.size() == 2);
  CHECK_FALSE(run.activity[1].speaking);
}

TEST_CASE("a user turn in progress when the robot starts ends there and is kept", "[self_voice]") {
  Rig rig;
  const Run run = play(*rig.pipeline, loud_between(5.0, 1.0, 2.5), robot_says(2.0, 2.6, *rig.pipeline));
  REQUIRE(run.finals.size() == 1);
  CHECK(run.finals[0].start == millis(1000));
  CHECK(run.finals[0].end <= millis(2000));
  CHECK(run.final_emitted_at[0] == millis(2000));  // at the "started" event, not after a silence
}

TEST_CASE("the gate closes for a tail after 'finished' and then opens again", "[self_voice]") {
  SelfVoiceGate gate(SelfVoiceConfig{});
  CHECK_FALSE(gate.gated(0, millis(20)));
  CHECK(gate.on_robot_speech(RobotSpeechState::kStarted, millis(100)));
  CHECK_FALSE(gate.on_robot_speech(RobotSpeechState::kViseme, millis(120)));
  CHECK(gate.gated(millis(100), millis(120)));
  gate.on_robot_speech(RobotSpeechState::kFinished, millis(1000));
  CHECK(gate.gated(millis(1280), millis(1300)));
  CHECK_FALSE(gate.gated(millis(1300), millis(1320)));
}

TEST_CASE("a lost 'finished' does not leave the robot deaf for ever", "[self_voice]") {
  SelfVoiceConfig c;
  c.max_gate_ms = 5000;
  SelfVoiceGate gate(c);
  gate.on_robot_speech(RobotSpeechState::kStarted, 0);
  CHECK(gate.gated(millis(4980), millis(5000)));
  CHECK_FALSE(gate.gated(millis(5000), millis(5020)));
  CHECK(gate.expired() == 1);
}

TEST_CASE("gating can be switched off", "[self_voice]") {
  SelfVoiceConfig c;
  c.enabled = false;
  SelfVoiceGate gate(c);
  gate.on_robot_speech(RobotSpeechState::kStarted, 0);
  CHECK_FALSE(gate.gated(0, millis(20)));
}

TEST_CASE("robot speech announced before the first audio still gates it", "[self_voice]") {
  Rig rig;
  CHECK(rig.pipeline->on_robot_speech(RobotSpeechState::kStarted).empty());
  // The audio's clock is far from 0 (a monotonic stamp): the jump must not expire the gate.
  const Run run = play(*rig.pipeline, loud_between(3.0, 0.5, 1.5), [](const audio::AudioChunk&, Run&) {}, 20,
                       millis(100000));
  CHECK(run.finals.empty());
  CHECK(rig.pipeline->stats().gate_expired == 0);
  CHECK(rig.pipeline->stats().gated_chunks == 150);
}

TEST_CASE("a jump in the audio time line moves the gate's tail with it", "[self_voice]") {
  SelfVoiceGate gate(SelfVoiceConfig{});
  gate.on_robot_speech(RobotSpeechState::kStarted, millis(1000));
  gate.on_robot_speech(RobotSpeechState::kFinished, millis(2000));  // gated until 2.3 s
  gate.rebase(millis(2000), millis(500));                           // the source restarted
  CHECK(gate.gated(millis(700), millis(720)));
  CHECK_FALSE(gate.gated(millis(800), millis(820)));
}
