// `nadine up` with a WAV file as the microphone (issue 8, "done when"): sentences spoken by flite
// reach sensor-gateway → asr-bridge (pocketsphinx) → agent (reflex brain) → animation-engine, and
// each becomes one perception/utterance that the robot answers once. The robot's own voice
// (speech/audio_out) is mixed back into the microphone by sensor-gateway's simulated room
// (`sensors.audio.echo`), so the microphone hears every answer — and no answer may come back as an
// utterance: as many robot responses as the person spoke sentences, none of them interrupted.
// asr-bridge's echo canceller (on by default when built with webrtc-audio-processing) cleans the
// microphone with speech/audio_out as the far end; its gated audio may then open a turn above the
// barge-in threshold, so the result also says the residual echo never did.
// A second case is the barge-in: the person speaks again while the robot is still answering; the
// echo canceller lets those words through, the agent stops the robot (robot_speech interrupted)
// and answers them.
//
// The mesh is started as `nadine up --config FILE --only ...` from the built executables
// (NADINE_BIN_DIR) on this test's private domain: every service but sensor-gateway first; once
// each one's heartbeat says active, a second `nadine up --only sensor-gateway` starts the file.
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cctype>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "nadine/audio/wav_file.h"
#include "nadine/common/lifecycle.h"
#include "nadine/dds/endpoint.h"
#include "nadine/dds/test_participants.h"
#include "nadine/dds/topics.h"
#include "nadine_child.h"

namespace fs = std::filesystem;
namespace ndds = nadine::dds;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {

// Sentences pocketsphinx decodes word for word in flite's slt voice, each answered briefly by a
// different reflex rule (a name told, a compliment, thanks). Misheard in the same voice, so not
// used: "Good job" ("the job"), "Thanks a lot" ("thanks alot"), "My favourite colour is blue"
// ("... is uglier"), "Goodbye" ("good bye").
const std::vector<std::string> kSentences = {"Hello, my name is Peter", "You are a good robot",
                                             "Thank you very much"};
constexpr double kLeadInSeconds = 2.0;  // silence before the first sentence: the VAD's noise floor settles
// Silence after each sentence: end of turn (0.6 s) + the answer's latency (about 0.5 s here) + the
// spoken answer (at most about 3 s for these) + the self-voice tail (0.3 s), with room to spare, so
// the robot never talks over the person and the echo of every answer is heard in silence.
constexpr double kGapSeconds = 6.5;
constexpr std::uint32_t kRate = 16000;
constexpr std::size_t kChunkFrames = 320;  // 20 ms at 16 kHz
constexpr std::uint32_t kTrailingMs = 1000;

const std::vector<std::string> kMeshServices = {
    "llm-gateway", "tool-hub", "memory-store", "affect-engine", "agent", "animation-engine", "asr-bridge"};

std::string normalised(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '\'')
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    else if (c == ' ' && !out.empty() && out.back() != ' ')
      out += ' ';
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

bool have_tools() {
  return std::system("command -v flite >/dev/null 2>&1 && command -v sox >/dev/null 2>&1") == 0 &&
         fs::exists("/usr/share/pocketsphinx/model/en-us/en-us");
}

// `text` in flite's slt voice, 16 kHz mono int16.
nadine::audio::PcmAudio flite(const std::string& text, const fs::path& dir, int index) {
  const fs::path raw = dir / ("flite_" + std::to_string(index) + ".wav");
  const fs::path wav = dir / ("sentence_" + std::to_string(index) + ".wav");
  const std::string cmd = "flite -voice slt -t '" + text + "' -o '" + raw.string() + "' && sox '" +
                          raw.string() + "' -r 16000 -c 1 -b 16 -e signed-integer '" + wav.string() + "'";
  REQUIRE(std::system(cmd.c_str()) == 0);
  auto audio = nadine::audio::read_wav_file(wav);
  REQUIRE(audio.ok());
  REQUIRE(audio->format == nadine::audio::AudioFormat{kRate, 1});
  return std::move(audio).value();
}

struct Recording {
  nadine::audio::PcmAudio audio;
  std::vector<std::pair<std::size_t, std::size_t>> speech;  // [first, last) frame of each sentence
};

// A sentence and the silence after it.
struct Line {
  std::string text;
  double gap_after_s = kGapSeconds;
};

Recording speak(const fs::path& dir, const std::vector<Line>& lines) {
  Recording r;
  r.audio.format = {kRate, 1};
  auto silence = [&](double seconds) {
    r.audio.samples.insert(r.audio.samples.end(), static_cast<std::size_t>(seconds * kRate), 0);
  };
  silence(kLeadInSeconds);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto sentence = flite(lines[i].text, dir, static_cast<int>(i));
    const std::size_t first = r.audio.samples.size();
    r.audio.samples.insert(r.audio.samples.end(), sentence.samples.begin(), sentence.samples.end());
    r.speech.emplace_back(first, r.audio.samples.size());
    silence(lines[i].gap_after_s);
  }
  return r;
}

// `nadine up --only ONLY` as a child on this test's domain; its output (and its services') goes to `log`.
std::unique_ptr<nadine::system_test::Child> up(const fs::path& config, const std::string& only, const fs::path& log) {
  return std::make_unique<nadine::system_test::Child>(
      std::vector<std::string>{nadine::system_test::bin_dir() + "/nadine", "up", "--config", config.string(), "--domain",
                               std::to_string(ndds::testing::test_domain()), "--only", only},
      log);
}

// What the mesh says, gathered from DDS callbacks.
struct Observed {
  std::mutex mutex;
  std::condition_variable changed;
  std::map<std::string, std::uint8_t> heartbeat_state;
  std::vector<nadine::Utterance> finals;
  std::set<std::string> partial_ids;
  std::vector<nadine::RobotResponse> last_segments;  // one per response
  std::map<std::string, std::string> response_text;  // response_id -> all segments
  std::vector<std::string> speech_states;            // "finished r-1", ...
  int interrupted = 0;
  int voice_onsets = 0;
  std::int64_t last_seq = -1;
  std::int64_t first_chunk_stamp = 0;  // the file's first sample, monotonic ns
  std::map<std::string, std::pair<std::int64_t, std::int64_t>>
      spoken;           // response_id -> first started, last finished
  int echo_chunks = 0;  // microphone chunks outside the person's sentences that carry sound
  std::map<std::string, std::int64_t> interrupted_at;  // response_id -> stamp of "interrupted"
};

template <typename Predicate>
bool wait_until(Observed& o, Clock::time_point deadline, Predicate done) {
  std::unique_lock lock(o.mutex);
  return o.changed.wait_until(lock, deadline, [&] { return done(); });
}

}  // namespace

namespace {

// What one run of the mesh with `lines` as the microphone's person showed.
struct MeshRun {
  fs::path dir;
  Recording recording;
  bool played = false;
  std::vector<nadine::Utterance> finals;
  std::vector<nadine::RobotResponse> answered;  // the last segment of each response
  std::map<std::string, std::pair<std::int64_t, std::int64_t>> spoken;  // response_id -> first started, last finished
  std::map<std::string, std::int64_t> interrupted_at;
  std::int64_t first_chunk_stamp = 0;
  int echo_chunks = 0, interrupted = 0;
  bool aec_on = false;
  long aec_far_frames = -1;
  int mic_code = -1, mesh_code = -1;
  std::string transcript, mic_log;
  // Monotonic ns of sample `index` of the recording, as sensor-gateway stamped it.
  double stamp_of(std::size_t index) const { return static_cast<double>(first_chunk_stamp) + index * 1e9 / kRate; }
};

// `nadine up` with every service but sensor-gateway, then sensor-gateway playing `lines` (with the
// simulated room echo), until the file has played and the robot's last answer is over.
MeshRun run_mesh(const std::string& name, const std::vector<Line>& lines) {
  MeshRun out;
  const auto t0 = Clock::now();
  const fs::path dir = fs::temp_directory_path() / ("nadine-wav-up-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "data");
  const Recording recording = speak(dir, lines);
  const fs::path wav = dir / "person.wav";
  REQUIRE(nadine::audio::write_wav_file(wav, recording.audio).ok());
  const std::int64_t total_chunks = static_cast<std::int64_t>(
      (recording.audio.samples.size() + kChunkFrames - 1) / kChunkFrames + kTrailingMs / 20);

  const fs::path config = dir / "robot.yaml";
  {
    std::ofstream out(config);
    out << "robot:\n  name: Nadine\n  data_dir: " << (dir / "data").string() << "\n  log_level: info\n"
        << "services:\n  grace_ms: 3000\n  launch:\n";
    for (const auto& s : kMeshServices) out << "    - " << s << "\n";
    out << "    - sensor-gateway\n"
        << "llm:\n  backend: reflex\n"
        << "sensors:\n  audio:\n    enabled: true\n    kind: wav\n    path: " << wav.string() << "\n"
        << "    pacing: realtime\n    trailing_silence_ms: " << kTrailingMs << "\n"
        << "    echo:\n      enabled: true\n      gain: 1.0\n      delay_ms: 30\n"
        << "asr:\n  backend: pocketsphinx\n";
  }

  Observed seen;
  auto participant = ndds::testing::participant("a");
  auto beats = ndds::Subscriber<nadine::Heartbeat>::create(
      participant, ndds::topics::kHeartbeat, [&](const nadine::Heartbeat& h) {
        std::lock_guard lock(seen.mutex);
        seen.heartbeat_state[h.service().to_string()] = h.state();
        seen.changed.notify_all();
      });
  auto utterances = ndds::Subscriber<nadine::Utterance>::create(participant, ndds::topics::kUtterance,
                                                                [&](const nadine::Utterance& u) {
                                                                  std::lock_guard lock(seen.mutex);
                                                                  if (u.is_final())
                                                                    seen.finals.push_back(u);
                                                                  else
                                                                    seen.partial_ids.insert(u.utterance_id());
                                                                  seen.changed.notify_all();
                                                                });
  auto responses = ndds::Subscriber<nadine::RobotResponse>::create(
      participant, ndds::topics::kRobotResponse, [&](const nadine::RobotResponse& r) {
        std::lock_guard lock(seen.mutex);
        seen.response_text[r.response_id()] +=
            (seen.response_text[r.response_id()].empty() ? "" : " ") + r.text();
        if (r.is_last_segment()) seen.last_segments.push_back(r);
        seen.changed.notify_all();
      });
  auto speech = ndds::Subscriber<nadine::RobotSpeech>::create(
      participant, ndds::topics::kRobotSpeech, [&](const nadine::RobotSpeech& s) {
        const std::string state = s.state().to_string();
        if (state == "viseme") return;
        std::lock_guard lock(seen.mutex);
        seen.speech_states.push_back(state + " " + s.response_id());
        if (state == "interrupted") {
          ++seen.interrupted;
          seen.interrupted_at[s.response_id()] = s.stamp();
        }
        auto& [started, finished] = seen.spoken[s.response_id()];
        if (state == "started" && started == 0) started = s.stamp();
        if (state == "finished") finished = std::max(finished, s.stamp());
        seen.changed.notify_all();
      });
  auto voice = ndds::Subscriber<nadine::VoiceActivity>::create(
      participant, ndds::topics::kVoiceActivity, [&](const nadine::VoiceActivity& v) {
        if (!v.speaking() || !v.partial_text().empty()) return;
        std::lock_guard lock(seen.mutex);
        ++seen.voice_onsets;
      });
  auto mic = ndds::Subscriber<nadine::AudioChunk>::create(
      participant, ndds::topics::kAudioChunk, [&](const nadine::AudioChunk& c) {
        const std::size_t first = static_cast<std::size_t>(c.seq()) * kChunkFrames;
        bool in_speech = false;
        for (const auto& [from, to] : recording.speech)
          in_speech |= first < to && first + kChunkFrames > from;
        int peak = 0;
        for (auto s : c.samples()) peak = std::max(peak, std::abs(static_cast<int>(s)));
        std::lock_guard lock(seen.mutex);
        if (!in_speech && peak > 300) ++seen.echo_chunks;
        // The file's first sample, from any chunk (this reader may have matched after seq 0).
        if (seen.first_chunk_stamp == 0)
          seen.first_chunk_stamp = c.stamp() - static_cast<std::int64_t>(c.seq()) * 20'000'000;
        seen.last_seq = std::max<std::int64_t>(seen.last_seq, c.seq());
        seen.changed.notify_all();
      });
  REQUIRE(beats.ok());
  REQUIRE(utterances.ok());
  REQUIRE(responses.ok());
  REQUIRE(speech.ok());
  REQUIRE(voice.ok());
  REQUIRE(mic.ok());

  std::string only;
  for (const auto& s : kMeshServices) only += (only.empty() ? "" : ",") + s;
  auto mesh = up(config, only, dir / "mesh.log");
  REQUIRE(mesh->started());
  // asr-bridge turns active after pocketsphinx loaded, the agent after its clients exist.
  const bool ready = wait_until(seen, Clock::now() + 60s, [&] {
    for (const auto& s : kMeshServices) {
      auto it = seen.heartbeat_state.find(s);
      if (it == seen.heartbeat_state.end() ||
          it->second != static_cast<std::uint8_t>(nadine::LifecycleState::kActive))
        return false;
    }
    return true;
  });
  INFO(mesh->output());
  REQUIRE(ready);
  const auto t_ready = Clock::now();

  auto microphone = up(config, "sensor-gateway", dir / "sensor-gateway.log");
  REQUIRE(microphone->started());
  const double audio_seconds = static_cast<double>(total_chunks) * 0.02;
  const auto deadline =
      Clock::now() + std::chrono::milliseconds(static_cast<long>(audio_seconds * 1000)) + 30s;
  // The whole file, then the robot's last answer finished (its echo lies inside the file).
  const bool played = wait_until(seen, deadline, [&] { return seen.last_seq >= total_chunks - 1; });
  const auto t_played = Clock::now();
  // An answer to the robot's own last words would come within ~1 s of their end, seconds before
  // the file ends; this short extra watch only catches a straggler.
  wait_until(seen, Clock::now() + 2s, [&] { return seen.last_segments.size() > lines.size(); });

  std::vector<nadine::Utterance> finals;
  std::vector<nadine::RobotResponse> answered;
  int echo_chunks = 0, interrupted = 0, onsets = 0;
  std::size_t partial_turns = 0;
  std::string transcript;
  {
    std::lock_guard lock(seen.mutex);
    finals = seen.finals;
    answered = seen.last_segments;
    echo_chunks = seen.echo_chunks;
    interrupted = seen.interrupted;
    onsets = seen.voice_onsets;
    partial_turns = seen.partial_ids.size();
    for (const auto& u : finals) transcript += "utterance " + u.utterance_id() + ": \"" + u.text() + "\"\n";
    for (const auto& r : answered)
      transcript += "response " + r.response_id() + " to " + r.utterance_id() + ": \"" +
                    seen.response_text[r.response_id()] + "\"\n";
    for (const auto& s : seen.speech_states) transcript += "robot_speech " + s + "\n";
    out.spoken = seen.spoken;
    out.interrupted_at = seen.interrupted_at;
    out.first_chunk_stamp = seen.first_chunk_stamp;
    // How long each answer was heard, and how much silence was left before the person spoke
    // again (the gap must hold the answer, or the robot talks over the next sentence).
    for (std::size_t i = 0; i < answered.size() && i < recording.speech.size(); ++i) {
      const auto& [started, last_finished] = seen.spoken[answered[i].response_id()];
      // An interrupted answer ends where it was cut.
      const auto cut = seen.interrupted_at.find(answered[i].response_id());
      const std::int64_t finished = cut != seen.interrupted_at.end() ? cut->second : last_finished;
      const double next =
          i + 1 < recording.speech.size() ? recording.speech[i + 1].first : recording.audio.frames();
      const double end_of_sentence = seen.first_chunk_stamp + recording.speech[i].second * 1e9 / kRate;
      const double next_sentence = seen.first_chunk_stamp + next * 1e9 / kRate;
      char line[200];
      std::snprintf(line, sizeof(line),
                    "answer %zu: starts %.2f s after the sentence, lasts %.2f s%s, %.2f s of silence left\n",
                    i + 1, (started - end_of_sentence) / 1e9, (finished - started) / 1e9,
                    cut != seen.interrupted_at.end() ? " (interrupted)" : "", (next_sentence - finished) / 1e9);
      transcript += line;
    }
  }
  const int mic_code = microphone->stop();
  const std::string mic_log = microphone->output();
  const int mesh_code = mesh->stop();
  const auto t_end = Clock::now();
  // asr-bridge's echo canceller (on by default when built with webrtc-audio-processing) says at
  // exit how much of the robot's voice (speech/audio_out) it was fed and how much echo it removed.
  const std::string mesh_log = mesh->output();
  const bool aec_on = mesh_log.find("echo cancellation on") != std::string::npos;
  long aec_far_frames = -1;
  std::string aec_line;
  if (const auto at = mesh_log.find("echo canceller: "); at != std::string::npos) {
    aec_line = mesh_log.substr(at, mesh_log.find('\n', at) - at);
    if (const auto f = aec_line.find(" frames, "); f != std::string::npos)
      aec_far_frames = std::strtol(aec_line.c_str() + f + 9, nullptr, 10);
  }
  auto seconds = [](Clock::duration d) { return std::chrono::duration<double>(d).count(); };
  WARN("wav_up: files + mesh ready " << seconds(t_ready - t0) << " s, audio " << audio_seconds
                                     << " s played in " << seconds(t_played - t_ready) << " s, total "
                                     << seconds(t_end - t0) << " s; echo chunks " << echo_chunks
                                     << ", voice onsets " << onsets << ", turns with partials "
                                     << partial_turns << "\n"
                                     << (aec_on ? aec_line : std::string("echo cancellation off")) << "\n"
                                     << transcript);
  out.dir = dir;
  out.recording = recording;
  out.played = played;
  out.finals = finals;
  out.answered = answered;
  out.echo_chunks = echo_chunks;
  out.interrupted = interrupted;
  out.aec_on = aec_on;
  out.aec_far_frames = aec_far_frames;
  out.mic_code = mic_code;
  out.mesh_code = mesh_code;
  out.transcript = transcript;
  out.mic_log = mic_log;
  return out;
}

}  // namespace

TEST_CASE("nadine up with a WAV microphone answers each spoken sentence once and never its own voice",
          "[system]") {
  if (!have_tools()) {
    WARN("skipped: flite, sox or pocketsphinx-en-us is not installed");
    return;
  }
  std::vector<Line> lines;
  for (const auto& sentence : kSentences) lines.push_back({sentence, kGapSeconds});
  const MeshRun run = run_mesh("answers", lines);
  const auto& finals = run.finals;
  const auto& answered = run.answered;
  INFO(run.transcript);
  INFO(run.mic_log);
  REQUIRE(run.played);

  // Each sentence became exactly one utterance, in order, word for word.
  REQUIRE(finals.size() == kSentences.size());
  for (std::size_t i = 0; i < kSentences.size(); ++i)
    CHECK(normalised(finals[i].text()) == normalised(kSentences[i]));
  // The robot answered each one once, and only those: its own voice, heard through the room, was
  // never taken for the person.
  REQUIRE(answered.size() == kSentences.size());
  for (std::size_t i = 0; i < kSentences.size(); ++i)
    CHECK(answered[i].utterance_id() == finals[i].utterance_id());
  CHECK(run.interrupted == 0);
  // The microphone did hear the robot (at least half a second of each answer), so the above means something.
  CHECK(run.echo_chunks >= 25 * static_cast<int>(kSentences.size()));
  // With the canceller on, the robot's voice reached it (20 ms chunks = 2 frames each, at least
  // half a second of each answer): the no-self-utterance result above held with it cleaning the
  // microphone and the barge-in threshold, not the plain gate, deciding during the answers.
  if (run.aec_on) CHECK(run.aec_far_frames >= 50 * static_cast<long>(kSentences.size()));
  CHECK(run.mic_code == 0);
  CHECK(run.mesh_code == 0);
  fs::remove_all(run.dir);
}

TEST_CASE("nadine up with a WAV microphone: the person talks over the robot's answer and is heard",
          "[system]") {
  if (!have_tools()) {
    WARN("skipped: flite, sox or pocketsphinx-en-us is not installed");
    return;
  }
  // "Are you a robot" gets the reflex brain's longest answer (about 7 s). The person speaks again 3.5 s
  // after their question ends: about 2.5 s into the answer, after the echo canceller converged
  // (about 1 s of the robot's voice), while the robot still has seconds to say.
  const MeshRun run = run_mesh("barge-in", {{"Are you a robot", 3.5}, {"Thank you very much", kGapSeconds}});
  INFO(run.transcript);
  INFO(run.mic_log);
  REQUIRE(run.played);
  if (!run.aec_on) {
    WARN("skipped: asr-bridge was built without webrtc-audio-processing (no echo cancellation)");
    return;
  }
  // Two utterances: the question, and the words said over the answer; the robot's own voice
  // became none.
  REQUIRE(run.finals.size() == 2);
  // (What pocketsphinx makes of the question decides which answer, and every one that can come is
  // longer than 3.5 s; the check is that it was being spoken when the person spoke again.)
  CHECK_FALSE(normalised(run.finals[1].text()).empty());
  // The second began while the first answer was being spoken, and that answer was cut short.
  REQUIRE(!run.answered.empty());
  const std::string first_answer = run.answered[0].response_id();
  CHECK(run.answered[0].utterance_id() == run.finals[0].utterance_id());
  REQUIRE(run.spoken.count(first_answer));
  const auto started = run.spoken.at(first_answer).first;
  CHECK(started > 0);
  CHECK(run.finals[1].start() > started);
  REQUIRE(run.interrupted_at.count(first_answer));
  CHECK(run.interrupted_at.at(first_answer) > run.finals[1].start());
  const double spoke_at = run.stamp_of(run.recording.speech[1].first);
  WARN("barge-in: the person spoke " << (spoke_at - started) / 1e9 << " s into the answer; the turn opened "
                                     << (run.finals[1].start() - spoke_at) / 1e9 << " s later (pre-roll included), the robot stopped "
                                     << (run.interrupted_at.at(first_answer) - spoke_at) / 1e9 << " s after the person began and "
                                     << (run.interrupted_at.at(first_answer) - run.stamp_of(run.recording.speech[1].second)) / 1e9
                                     << " s after they ended; heard \"" << run.finals[1].text() << "\"");
  // The words said over the robot were answered.
  bool second_answered = false;
  for (const auto& r : run.answered) second_answered |= r.utterance_id() == run.finals[1].utterance_id();
  CHECK(second_answered);
  CHECK(run.mic_code == 0);
  CHECK(run.mesh_code == 0);
  fs::remove_all(run.dir);
}
