// asr-bridge over DDS, end to end: flite sentences in a WAV -> a sensor-gateway-like publisher on
// sensor/audio_chunk -> asr-bridge -> perception/utterance. First the adapter in-process, then the
// asr-bridge executable as a child process.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <fstream>

#include "asr_adapter.h"
#include "nadine/asr/word_error_rate.h"
#include "nadine/dds/endpoint.h"
#include "nadine/dds/test_participants.h"
#include "nadine/dds/topics.h"
#include "echo_scene.h"
#include "test_audio.h"

using namespace std::chrono_literals;
using namespace nadine;
using namespace nadine::asr;
namespace ndds = nadine::dds;

namespace {

bool have_speech_tools() {
  return test::have_flite() && std::filesystem::exists("/usr/share/pocketsphinx/model/en-us/en-us.lm.bin");
}

// Sentences with pauses, as one recording.
audio::PcmAudio recording(const std::vector<std::string>& sentences, const std::string& voice = "slt") {
  audio::PcmAudio a;
  a.format = {16000, 1};
  test::append_silence(a, 0.4);
  for (const auto& s : sentences) {
    auto speech = test::flite_speech(s, voice);
    REQUIRE(speech.has_value());
    test::append(a, *speech);
    test::append_silence(a, 1.0);
  }
  return a;
}

// What sensor-gateway does with a WAV source: 20 ms chunks on sensor/audio_chunk. It waits for
// acknowledgment every 25 chunks, so KEEP_LAST 50 never overwrites an undelivered chunk.
std::size_t publish_wav(ndds::Publisher<nadine::AudioChunk>& pub, const audio::PcmAudio& audio, std::uint64_t first_seq,
                        Nanos start) {
  ManualClock clock(start);
  audio::AudioSourceConfig sc;
  sc.mic_id = 1;
  sc.path = "test";
  sc.pacing = "fast";
  sc.trailing_silence_ms = 0;
  audio::WavAudioSource source(sc, audio, clock, audio::advance_manual_clock(clock));
  REQUIRE(source.open().ok());
  std::size_t sent = 0;
  while (true) {
    auto chunk = source.read_chunk();
    REQUIRE(chunk.ok());
    if (!chunk->has_value()) break;
    const audio::AudioChunk& c = **chunk;
    nadine::AudioChunk m;
    m.mic_id(c.mic_id);
    m.seq(static_cast<std::uint32_t>(first_seq + c.seq));
    m.stamp(c.stamp);
    m.sample_rate(c.sample_rate);
    m.channels(c.channels);
    m.samples(c.samples);
    REQUIRE(pub.write(m));
    if (++sent % 25 == 0) REQUIRE(pub.wait_for_acknowledgments(10000ms));
  }
  REQUIRE(pub.wait_for_acknowledgments(10000ms));
  return sent;
}

void process_until(AsrAdapter& adapter, std::uint64_t inputs) {
  const auto end = std::chrono::steady_clock::now() + 30s;
  while (adapter.inputs_received() < inputs && std::chrono::steady_clock::now() < end) {
    adapter.wait_for_work(100ms);
    adapter.process();
  }
  adapter.process();
  REQUIRE(adapter.inputs_received() >= inputs);
}

std::vector<nadine::Utterance> finals(ndds::Subscriber<nadine::Utterance>& sub, std::size_t count) {
  std::vector<nadine::Utterance> out;
  while (out.size() < count) {
    auto u = sub.wait_for([](const nadine::Utterance& x) { return x.is_final(); }, 30s);
    if (!u) break;
    out.push_back(*u);
  }
  return out;
}

}  // namespace

TEST_CASE("spoken sentences on sensor/audio_chunk come back as utterances", "[dds]") {
  if (!have_speech_tools()) {
    WARN("skipped: flite, sox or pocketsphinx-en-us is not installed");
    return;
  }
  AsrConfig config;
  auto pipeline = AsrPipeline::create(config, "dds");
  REQUIRE(pipeline.ok());
  auto adapter = AsrAdapter::create(ndds::testing::participant("a"), std::move(pipeline).value(),
                                    SystemClock::instance());
  REQUIRE(adapter.ok());
  auto audio_pub = ndds::Publisher<nadine::AudioChunk>::create(ndds::testing::participant("b"), ndds::topics::kAudioChunk);
  auto speech_pub = ndds::Publisher<nadine::RobotSpeech>::create(ndds::testing::participant("b"), ndds::topics::kRobotSpeech);
  auto utterances = ndds::Subscriber<nadine::Utterance>::create(ndds::testing::participant("b"), ndds::topics::kUtterance);
  auto activity = ndds::Subscriber<nadine::VoiceActivity>::create(ndds::testing::participant("b"), ndds::topics::kVoiceActivity);
  REQUIRE(audio_pub.ok());
  REQUIRE(speech_pub.ok());
  REQUIRE(utterances.ok());
  REQUIRE(activity.ok());
  REQUIRE((*audio_pub)->wait_for_matched(1, 10s));
  REQUIRE((*speech_pub)->wait_for_matched(1, 10s));
  REQUIRE((*utterances)->wait_for_matched(1, 10s));
  REQUIRE((*activity)->wait_for_matched(1, 10s));

  SECTION("two sentences, two final utterances, the words right") {
    const std::vector<std::string> said = {"What is your name", "Nice to meet you"};
    const std::size_t chunks = publish_wav(**audio_pub, recording(said), 0, millis(1000));
    process_until(**adapter, chunks);
    const auto got = finals(**utterances, 2);
    REQUIRE(got.size() == 2);
    WordErrors total;
    for (std::size_t i = 0; i < 2; ++i) {
      const auto e = word_errors(said[i], got[i].text());
      total.edits += e.edits;
      total.reference_words += e.reference_words;
      CHECK(got[i].start() >= millis(1000));
      CHECK(got[i].end() > got[i].start());
      CHECK(std::isnan(got[i].direction_deg()));  // mono: no direction
      CHECK_FALSE(got[i].utterance_id().empty());
    }
    CHECK(total.edits == 0);  // measured: both exact
    CHECK(got[0].utterance_id() != got[1].utterance_id());
    CHECK((*adapter)->pipeline().stats().missing_chunks == 0);
    // Voice activity: speaking / silent per turn (and partials with text in between).
    std::size_t on = 0, off = 0, partial = 0;
    for (const auto& va : (*activity)->take_all()) {
      if (!va.partial_text().empty()) ++partial;
      else if (va.speaking()) ++on;
      else ++off;
    }
    CHECK(on == 2);
    CHECK(off == 2);
    CHECK(partial >= 1);
  }

  SECTION("the robot's own voice, announced on speech/robot_speech, is not transcribed") {
    nadine::RobotSpeech started;
    started.response_id("r-1");
    started.state("started");
    REQUIRE((*speech_pub)->write(started));
    REQUIRE((*speech_pub)->wait_for_acknowledgments(10000ms));  // in the inbox before the audio
    std::size_t chunks = publish_wav(**audio_pub, recording({"Hello, I am Nadine"}, "awb"), 10000, millis(60000));
    nadine::RobotSpeech finished = started;
    finished.state("finished");
    REQUIRE((*speech_pub)->write(finished));
    REQUIRE((*speech_pub)->wait_for_acknowledgments(10000ms));
    chunks += publish_wav(**audio_pub, recording({"How are you today"}), 20000, millis(90000)) + 2;
    process_until(**adapter, chunks);
    const auto got = finals(**utterances, 1);
    REQUIRE(got.size() == 1);
    CHECK(got[0].text() == "how are you today");
    CHECK((*utterances)->wait_for([](const nadine::Utterance& x) { return x.is_final(); }, 500ms) == std::nullopt);
    CHECK((*adapter)->pipeline().stats().gated_chunks > 50);
  }
}

TEST_CASE("over DDS, the robot's voice on speech/audio_out is cancelled and a barge-in is heard", "[dds][aec]") {
  if (!have_speech_tools() || !echo_cancellation_available()) {
    WARN("skipped: flite, sox, pocketsphinx-en-us or webrtc-audio-processing is missing");
    return;
  }
  AsrConfig config;
  config.partial_interval_ms = 0;
  // The test hands over the robot's whole sentence before the microphone audio (so nothing depends
  // on how two topics interleave): the far-end queue must hold all of it.
  config.echo_cancel.max_far_end_ms = 10000;
  auto pipeline = AsrPipeline::create(config, "dds-aec");
  REQUIRE(pipeline.ok());
  REQUIRE((*pipeline)->echo_canceller() != nullptr);  // mode auto, built with WebRTC
  auto adapter = AsrAdapter::create(ndds::testing::participant("a"), std::move(pipeline).value(),
                                    SystemClock::instance());
  REQUIRE(adapter.ok());
  auto mic_pub = ndds::Publisher<nadine::AudioChunk>::create(ndds::testing::participant("b"), ndds::topics::kAudioChunk);
  auto far_pub = ndds::Publisher<nadine::AudioChunk>::create(ndds::testing::participant("b"), ndds::topics::kAudioOut);
  auto speech_pub = ndds::Publisher<nadine::RobotSpeech>::create(ndds::testing::participant("b"), ndds::topics::kRobotSpeech);
  auto utterances = ndds::Subscriber<nadine::Utterance>::create(ndds::testing::participant("b"), ndds::topics::kUtterance);
  auto activity = ndds::Subscriber<nadine::VoiceActivity>::create(ndds::testing::participant("b"), ndds::topics::kVoiceActivity);
  REQUIRE(mic_pub.ok());
  REQUIRE(far_pub.ok());
  REQUIRE(speech_pub.ok());
  REQUIRE(utterances.ok());
  REQUIRE(activity.ok());
  REQUIRE((*mic_pub)->wait_for_matched(1, 10s));
  REQUIRE((*far_pub)->wait_for_matched(1, 10s));
  REQUIRE((*speech_pub)->wait_for_matched(1, 10s));
  REQUIRE((*utterances)->wait_for_matched(1, 10s));
  REQUIRE((*activity)->wait_for_matched(1, 10s));

  const auto robot = test::flite_speech(test::kRobotLine, "rms");
  const auto user = test::flite_speech(test::kUserLine, "slt");
  REQUIRE(robot.has_value());
  REQUIRE(user.has_value());
  const double user_at = 5.0;  // 4 s into the robot's sentence
  const test::Scene sc = test::make_scene(*robot, &*user, user_at);
  const Nanos start = millis(200000);

  nadine::RobotSpeech started;
  started.response_id("r-aec");
  started.state("started");
  REQUIRE((*speech_pub)->write(started));
  REQUIRE((*speech_pub)->wait_for_acknowledgments(10000ms));
  // speech/audio_out as animation-engine publishes it: 22.05 kHz chunks stamped with play time.
  std::size_t inputs = 1;
  std::size_t sent = 0;
  for (audio::AudioChunk c : test::far_chunks(sc)) {
    nadine::AudioChunk m;
    m.seq(static_cast<std::uint32_t>(c.seq));
    m.stamp(start + c.stamp);
    m.sample_rate(c.sample_rate);
    m.channels(c.channels);
    m.samples(c.samples);
    m.response_id("r-aec");
    REQUIRE((*far_pub)->write(m));
    ++inputs;
    if (++sent % 25 == 0) REQUIRE((*far_pub)->wait_for_acknowledgments(10000ms));
  }
  REQUIRE((*far_pub)->wait_for_acknowledgments(10000ms));
  // The microphone: the robot's echo with the user's sentence on top; the robot's "finished" when
  // its sentence has played (the mic stream goes on for the end of the user's turn).
  audio::PcmAudio mic;
  mic.format = {16000, 1};
  mic.samples = sc.mic;
  inputs += publish_wav(**mic_pub, mic, 0, start);
  nadine::RobotSpeech finished = started;
  finished.state("finished");
  REQUIRE((*speech_pub)->write(finished));
  REQUIRE((*speech_pub)->wait_for_acknowledgments(10000ms));
  inputs += 1;
  process_until(**adapter, inputs);

  const auto got = finals(**utterances, 1);
  REQUIRE(got.size() == 1);
  // The same audio as the in-process barge-in test: measured "you aren't a robot".
  CHECK(word_errors(test::kUserLine, got[0].text()).edits <= 2);
  CHECK(got[0].start() >= start + millis(static_cast<Nanos>(user_at * 1000) - 400));
  CHECK(got[0].start() < start + millis(static_cast<Nanos>(sc.robot_end * 1000)));  // while the robot spoke
  CHECK((*utterances)->wait_for([](const nadine::Utterance& x) { return x.is_final(); }, 500ms) == std::nullopt);
  // voice_activity speaking: true while the robot talks is what the agent takes as barge-in.
  std::size_t onsets = 0;
  for (const auto& va : (*activity)->take_all())
    if (va.speaking() && va.partial_text().empty()) ++onsets;
  CHECK(onsets == 1);
  const auto& stats = (*adapter)->pipeline().stats();
  CHECK(stats.barge_in_turns == 1);
  CHECK(stats.far_end_chunks == sent);
  const auto echo = (*adapter)->pipeline_mut().echo_canceller()->stats();
  CHECK(echo.dropped_far_frames == 0);
  // Measured 8.9 dB: the user's voice, which must stay, counts as un-cancelled energy here.
  CHECK(echo.erle_db().value_or(0) > 5.0);
}

TEST_CASE("the asr-bridge executable turns published audio into an utterance", "[dds]") {
  if (!have_speech_tools()) {
    WARN("skipped: flite, sox or pocketsphinx-en-us is not installed");
    return;
  }
  const char* bin_dir = std::getenv("NADINE_BIN_DIR");
  REQUIRE(bin_dir != nullptr);
  const std::string bin = std::string(bin_dir) + "/asr-bridge";
  const std::string config_path = NADINE_BINARY_DIR "/asr_dds_test_config.yaml";
  {
    std::ofstream config(config_path);
    config << "robot:\n  data_dir: " << NADINE_BINARY_DIR << "/asr_dds_test_data\n"
           << "asr:\n  backend: pocketsphinx\n  partial_interval_ms: 0\n";
  }
  auto audio_pub = ndds::Publisher<nadine::AudioChunk>::create(ndds::testing::participant("b"), ndds::topics::kAudioChunk);
  auto utterances = ndds::Subscriber<nadine::Utterance>::create(ndds::testing::participant("b"), ndds::topics::kUtterance);
  REQUIRE(audio_pub.ok());
  REQUIRE(utterances.ok());
  const std::string domain = std::to_string(ndds::testing::test_domain());
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    execl(bin.c_str(), bin.c_str(), "--config", config_path.c_str(), "--domain", domain.c_str(), "--log-level", "warn",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // The bridge subscribes once its recogniser is loaded; matching means it is listening.
  const bool matched = (*audio_pub)->wait_for_matched(1, 30s) && (*utterances)->wait_for_matched(1, 30s);
  if (matched) publish_wav(**audio_pub, recording({"Where do you live"}), 0, millis(5000));
  const auto got = matched ? finals(**utterances, 1) : std::vector<nadine::Utterance>{};
  kill(child, SIGTERM);
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  REQUIRE(matched);
  REQUIRE(got.size() == 1);
  // pocketsphinx hears "where did you live" for this voice (the one error of the WER corpus).
  CHECK(word_errors("Where do you live", got[0].text()).edits <= 1);
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
}
