// The spy's recordings and live view, checked by readers nobody here wrote (npm, installed into
// the build tree by tools/spy/test/js/install.sh): the official MCAP TypeScript reader reads a
// recording of the robot's topics whole, a round trip record → replay → record gives the same
// messages, replay refuses a live domain without --force, and a Foxglove WebSocket client
// subscribes to perception/utterance and affect/state on the live bridge and decodes them.
// Fast DDS publishers play the services (the spy is Cyclone: every check also crosses vendors).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "nadine/dds/endpoint.h"
#include "nadine/dds/test_participants.h"
#include "nadine/recording/mcap.h"
#include "nadine/security/keystore.h"
#include "nadine/security_tool/keystore_builder.h"
#include "nadine/spy/cyclone_bus.h"

namespace ndds = nadine::dds;
namespace mcap = nadine::recording::mcap;
using namespace std::chrono_literals;
using nlohmann::json;

namespace {

namespace fs = std::filesystem;

fs::path scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::path(NADINE_BINARY_DIR) / "spy_recording_test";
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string npm_prefix() {
  const char* p = std::getenv("NADINE_NPM_PREFIX");
  return p ? p : std::string(NADINE_BINARY_DIR) + "/npm";
}

// The reference clients, or a skip (exit 77) that says why they are missing.
void require_npm_clients() {
  setenv("NADINE_NPM_PREFIX", npm_prefix().c_str(), 0);  // for the node scripts (run by hand: <build>/npm)
  if (fs::exists(npm_prefix() + "/node_modules/@mcap/core") &&
      fs::exists(npm_prefix() + "/node_modules/@foxglove/ws-protocol"))
    return;
  std::string why = "run tools/spy/test/js/install.sh " + npm_prefix();
  std::ifstream reason(npm_prefix() + "/npm-unavailable");
  if (reason) std::getline(reason, why);
  std::printf("SKIPPED: the npm reference clients are not installed: %s\n", why.c_str());
  std::fflush(stdout);
  std::_Exit(77);
}

std::string bin(const std::string& name) {
  const char* dir = std::getenv("NADINE_BIN_DIR");
  return (dir ? std::string(dir) : std::string(NADINE_BINARY_DIR) + "/bin") + "/" + name;
}

std::string script(const std::string& name) {
  return std::string(NADINE_SOURCE_DIR) + "/tools/spy/test/js/" + name;
}

std::string domain() {
  return std::to_string(ndds::testing::test_domain());
}

// A child process with its output in a file; stopped with SIGTERM (the spy's Ctrl-C) if still running.
class Process {
 public:
  Process(std::vector<std::string> argv, const std::string& log_name)
      : log_((scratch() / log_name).string()) {
    pid_ = fork();
    if (pid_ == 0) {
      if (std::FILE* out = std::fopen(log_.c_str(), "w")) {
        dup2(fileno(out), STDOUT_FILENO);
        dup2(fileno(out), STDERR_FILENO);
      }
      std::vector<char*> args;
      for (auto& a : argv) args.push_back(a.data());
      args.push_back(nullptr);
      execvp(args[0], args.data());
      _exit(127);
    }
  }
  ~Process() { stop(); }
  // Exit code once it has exited; nullopt while it runs.
  std::optional<int> poll() {
    if (pid_ <= 0) return code_;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    return pid_ <= 0 ? code_ : std::nullopt;
  }
  int wait() {
    if (pid_ > 0) {
      int status = 0;
      waitpid(pid_, &status, 0);
      pid_ = -1;
      code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    return code_.value_or(-1);
  }
  int stop() {
    if (pid_ > 0) kill(pid_, SIGTERM);
    return wait();
  }
  std::string output() const {
    std::ifstream in(log_);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

 private:
  pid_t pid_ = -1;
  std::optional<int> code_;
  std::string log_;
};

// Polls `done` every 20 ms, for at most `limit` (a failure guard, not a measured threshold).
template <class F>
bool eventually(F&& done, std::chrono::seconds limit = 60s) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(20ms);
  }
  return done();
}

// What the "services" publish: each reliable sample acknowledged before the next, so the counts
// below are exact (affect/state keeps one sample: an unacknowledged one would be replaced).
struct Published {
  int utterances = 0, affect = 0, faces = 0, responses = 0, frames = 0;
};

template <class T>
std::unique_ptr<ndds::Publisher<T>> publisher(const ndds::TopicSpec& spec) {
  auto pub = ndds::Publisher<T>::create(ndds::testing::participant("services"), spec).value();
  REQUIRE(pub->wait_for_matched(1, 30s));
  return pub;
}

nadine::Utterance utterance(int i) {
  nadine::Utterance u;
  u.utterance_id("utt-" + std::to_string(i));
  u.user_id("u-7");
  u.text("hello robot, line " + std::to_string(i));
  u.confidence(0.9f);
  u.is_final(true);
  u.stamp(1000 + i);
  return u;
}

nadine::AffectState affect(int i) {
  nadine::AffectState a;
  a.stamp(2000 + i);
  a.emotion().label("happiness");
  a.emotion().intensity(0.1 * i);
  a.mood().pad().p(0.25);
  a.mood().pad().a(-0.5 + 0.01 * i);
  a.mood().octant("Relaxed");
  a.mood().strength("moderate");
  a.personality().extraversion(0.75);
  return a;
}

Published publish_scenario(int n) {
  Published p;
  // The camera's writer first: best effort has no resending, so its frames go out only after an
  // acknowledgment from the recorder on a writer announced later (announcements arrive in order),
  // i.e. once the recorder knows the camera too.
  auto camera = publisher<nadine::VideoFrame>(ndds::topics::kVideoFrame);
  auto talk = publisher<nadine::Utterance>(ndds::topics::kUtterance);
  auto mood = publisher<nadine::AffectState>(ndds::topics::kAffectState);
  auto faces = publisher<nadine::FaceArray>(ndds::topics::kFaces);
  auto answer = publisher<nadine::RobotResponse>(ndds::topics::kRobotResponse);
  for (int i = 0; i < n; ++i) {
    nadine::FaceArray fa;
    fa.seq(i);
    fa.stamp(5000 + i);  // the frame's stamp, as vision sets it
    nadine::Face face;
    face.track_id(3);
    face.user_id("u-7");
    face.name("Sarah");
    face.bbox().x(10.0f + i);
    face.bbox().y(20.0f);
    face.bbox().width(40.0f);
    face.bbox().height(50.0f);
    face.expression().label("happiness");
    fa.faces().push_back(face);
    REQUIRE(faces->write(fa));
    ++p.faces;
    REQUIRE(talk->write(utterance(i)));
    ++p.utterances;
    REQUIRE(mood->write(affect(i)));
    ++p.affect;
    REQUIRE(mood->wait_for_acknowledgments(10s));
    nadine::VideoFrame frame;
    frame.camera_id(0);
    frame.seq(i);
    frame.stamp(5000 + i);
    frame.width(4);
    frame.height(2);
    frame.encoding("jpeg");
    frame.data(std::vector<uint8_t>{0xFF, 0xD8, 0xFF, 0xE0, static_cast<uint8_t>(i), 0xFF, 0xD9});
    if (camera->write(frame)) ++p.frames;
    nadine::RobotResponse r;
    r.response_id("resp-" + std::to_string(i));
    r.text("Hi Sarah, number " + std::to_string(i));
    r.appraisal().emotion("happiness");
    REQUIRE(answer->write(r));
    ++p.responses;
  }
  for (auto* w : std::initializer_list<ndds::WriterBase*>{talk.get(), faces.get(), answer.get()})
    REQUIRE(w->wait_for_acknowledgments(10s));
  return p;
}

// @mcap/core's report of a file (tools/spy/test/js/mcap_check.cjs).
json official_report(const std::string& file) {
  Process node({"node", script("mcap_check.cjs"), file}, fs::path(file).filename().string() + ".check.log");
  const int code = node.wait();
  const std::string out = node.output();
  INFO(out);
  const auto brace = out.find('{');
  json report = brace == std::string::npos ? json() : json::parse(out.substr(brace), nullptr, false);
  REQUIRE(report.is_object());
  CHECK(report["errors"] == json::array());
  CHECK(code == 0);
  return report;
}

// The messages of a recording per topic, decoded to JSON, in log time order.
std::map<std::string, std::vector<json>> decoded(const std::string& file,
                                                 const std::vector<std::string>& topics) {
  auto reader = mcap::Reader::open(file).value();
  std::map<std::string, std::vector<json>> out;
  mcap::ReadOptions options;
  options.topics = topics;
  REQUIRE(reader
              ->read_messages(
                  [&](const mcap::Channel& ch, const mcap::Message& m) {
                    auto j = nadine::spy::cdr_to_json(ch.topic, m.data);
                    REQUIRE(j.ok());
                    out[ch.topic].push_back(*j);
                    return true;
                  },
                  options)
              .ok());
  return out;
}

std::unique_ptr<Process> start_recorder(const std::string& file, const std::string& topics,
                                        const std::string& log, const std::string& compression = "zstd") {
  auto rec = std::make_unique<Process>(
      std::vector<std::string>{bin("nadine-spy"), "record", file, "--domain", domain(), "--topics", topics,
                               "--compression", compression},
      log);
  // It says so once its readers exist; the publishers then wait for the match.
  REQUIRE(eventually(
      [&] { return rec->output().find("recording ") != std::string::npos || rec->poll().has_value(); }));
  REQUIRE_FALSE(rec->poll().has_value());
  return rec;
}

const std::string kTopics =
    "perception/utterance,affect/state,perception/faces,dialogue/robot_response,sensor/video_frame";
const std::vector<std::string> kReliable = {"perception/utterance", "affect/state", "perception/faces",
                                            "dialogue/robot_response"};

}  // namespace

TEST_CASE(
    "a recording of the robot's topics reads whole in the official MCAP reader; record, replay, record gives "
    "the same messages") {
  require_npm_clients();
  const std::string first = (scratch() / "first.mcap").string();
  Published published;
  {
    auto rec = start_recorder(first, kTopics, "record1.log");
    published = publish_scenario(12);
    REQUIRE(rec->stop() == 0);
    INFO(rec->output());
    CHECK(rec->output().find("recorded ") != std::string::npos);
  }

  // Our own reader and the official one agree on what is in the file.
  auto reader = mcap::Reader::open(first).value();
  REQUIRE(reader->summary().indexed);
  CHECK(reader->verify().ok());
  const json report = official_report(first);
  const json& ch = report["channels"];
  CHECK(report["library"] == "nadine-recording");
  CHECK(report["compressions"] == json::array({"zstd"}));
  CHECK(report["streamDone"] == true);
  CHECK(report["dataSectionCrcOk"] == true);
  CHECK(report["indexedMessages"] == report["statistics"]["messageCount"]);
  CHECK(report["streamedMessages"] == report["statistics"]["messageCount"]);
  CHECK(report["records"]["MessageIndex"].get<int>() > 0);
  CHECK(report["records"]["ChunkIndex"].get<int>() > 0);
  CHECK(report["records"]["SummaryOffset"].get<int>() > 0);
  CHECK(ch["perception/utterance"]["count"] == published.utterances);
  CHECK(ch["affect/state"]["count"] == published.affect);
  CHECK(ch["perception/faces"]["count"] == published.faces);
  CHECK(ch["dialogue/robot_response"]["count"] == published.responses);
  const int frames = ch["sensor/video_frame"]["count"].get<int>();  // best effort: at most all
  CHECK(frames >= 1);
  CHECK(frames <= published.frames);
  CHECK(ch["sensor/video_frame/compressed"]["count"] == frames);
  CHECK(ch["perception/faces/annotations"]["count"] == published.faces);
  CHECK(ch["perception/utterance"]["schemaName"] == "nadine::Utterance");
  CHECK(ch["perception/utterance"]["schemaEncoding"] == "omgidl");
  CHECK(ch["perception/utterance"]["messageEncoding"] == "cdr");
  CHECK(ch["sensor/video_frame/compressed"]["schemaName"] == "foxglove.CompressedImage");
  CHECK(ch["sensor/video_frame/compressed"]["schemaEncoding"] == "jsonschema");
  // Decoded by Foxglove's own CDR/IDL reader from the schema in the file.
  CHECK(ch["perception/utterance"]["first"]["text"] == "hello robot, line 0");
  CHECK(ch["perception/utterance"]["first"]["user_id"] == "u-7");
  CHECK(ch["affect/state"]["first"]["mood"]["octant"] == "Relaxed");
  CHECK(ch["perception/faces/annotations"]["first"]["texts"][0]["text"] == "Sarah · happiness");
  CHECK(ch["sensor/video_frame/compressed"]["first"]["format"] == "jpeg");
  // An image and the faces found in it share the frame's stamp, which pairs them in Foxglove.
  const json image_time = ch["sensor/video_frame/compressed"]["first"]["timestamp"];
  CHECK(image_time["sec"] == 0);
  CHECK(image_time["nsec"].get<long>() >= 5000);
  CHECK(image_time["nsec"].get<long>() < 5000 + 12);
  CHECK(ch["perception/faces/annotations"]["first"]["texts"][0]["timestamp"] ==
        json({{"sec", 0}, {"nsec", 5000}}));
  CHECK(ch["perception/faces/annotations"]["first"]["points"][0]["timestamp"] ==
        json({{"sec", 0}, {"nsec", 5000}}));
  // Receive time and the writer's source stamp, both kept (Fast DDS stamps on the same clock).
  const auto log_time = std::stoull(ch["perception/utterance"]["firstLogTime"].get<std::string>());
  const auto publish_time = std::stoull(ch["perception/utterance"]["firstPublishTime"].get<std::string>());
  CHECK(publish_time > 0);
  CHECK(publish_time != log_time);

  // The guard: a live writer of a recorded topic stops the replay unless --force.
  {
    auto live = ndds::Publisher<nadine::Utterance>::create(ndds::testing::participant("services"),
                                                           ndds::topics::kUtterance)
                    .value();
    Process refused({bin("nadine-spy"), "replay", first, "--domain", domain(), "--wait-ms", "20000"},
                    "refused.log");
    CHECK(refused.wait() == 3);
    CHECK(refused.output().find("live writers of perception/utterance") != std::string::npos);
    CHECK(refused.output().find("--force") != std::string::npos);
  }

  // Round trip: replay the recording (faster) while a second recorder listens, in lz4 chunks.
  const std::string second = (scratch() / "second.mcap").string();
  {
    auto rec = start_recorder(second, kTopics, "record2.log", "lz4");
    Process replay({bin("nadine-spy"), "replay", first, "--domain", domain(), "--rate", "4", "--force",
                    "--wait-ms", "30000"},
                   "replay.log");
    REQUIRE(replay.wait() == 0);
    INFO(replay.output());
    CHECK(replay.output().find("0 refused") != std::string::npos);
    REQUIRE(rec->stop() == 0);
  }
  // @mcap/core reads the lz4 chunks with @mcap/support's decompress handler (@foxglove/wasm-lz4).
  const json lz4_report = official_report(second);
  CHECK(lz4_report["compressions"] == json::array({"lz4"}));
  CHECK(lz4_report["streamedMessages"] == lz4_report["statistics"]["messageCount"]);
  CHECK(lz4_report["channels"]["perception/utterance"]["count"] == published.utterances);
  CHECK(lz4_report["channels"]["perception/utterance"]["first"]["text"] == "hello robot, line 0");
  const auto before = decoded(first, kReliable);
  const auto after = decoded(second, kReliable);
  for (const auto& topic : kReliable) {
    INFO(topic);
    REQUIRE(after.count(topic));
    CHECK(after.at(topic) == before.at(topic));
  }

  // spy info reads the summary.
  Process info({bin("nadine-spy"), "info", second, "--verify"}, "info.log");
  CHECK(info.wait() == 0);
  const std::string text = info.output();
  CHECK(text.find("perception/utterance") != std::string::npos);
  CHECK(std::regex_search(text, std::regex("perception/utterance\\s+12\\s+cdr")));
  CHECK(text.find("verify:    data section and chunk CRCs match") != std::string::npos);
  CHECK(text.find("compression: lz4") != std::string::npos);

  // A compression the spy does not write is refused before anything is recorded.
  Process bad({bin("nadine-spy"), "record", (scratch() / "bad.mcap").string(), "--domain", domain(),
               "--compression", "gzip"},
              "bad_compression.log");
  CHECK(bad.wait() == 2);
  CHECK(bad.output().find("--compression is zstd, lz4 or none, not gzip") != std::string::npos);
}

TEST_CASE(
    "a Foxglove WebSocket client subscribes to the live bridge and decodes what the robot says and feels") {
  require_npm_clients();
  Process bridge({bin("nadine-spy"), "foxglove", "--domain", domain(), "--port", "0"}, "bridge.log");
  std::smatch port;
  REQUIRE(eventually([&] {
    const std::string out = bridge.output();
    return std::regex_search(out, port, std::regex("ws://127\\.0\\.0\\.1:(\\d+)")) ||
           bridge.poll().has_value();
  }));
  REQUIRE_FALSE(bridge.poll().has_value());
  const std::string url = "ws://127.0.0.1:" + port[1].str();
  Process client({"node", script("ws_client.cjs"), url, "perception/utterance,affect/state", "3"},
                 "ws_client.log");

  // The robot talks until the client has what it asked for (it subscribes once advertised).
  auto talk = ndds::Publisher<nadine::Utterance>::create(ndds::testing::participant("robot"),
                                                         ndds::topics::kUtterance)
                  .value();
  auto mood = ndds::Publisher<nadine::AffectState>::create(ndds::testing::participant("robot"),
                                                           ndds::topics::kAffectState)
                  .value();
  int i = 0;
  const bool finished = eventually(
      [&] {
        if (client.poll().has_value()) return true;
        talk->write(utterance(i));
        mood->write(affect(i));
        ++i;
        std::this_thread::sleep_for(30ms);
        return false;
      },
      90s);
  REQUIRE(finished);
  const std::string out = client.output();
  INFO(out);
  REQUIRE(client.wait() == 0);
  int utterances = 0, feelings = 0;
  bool advertised_schema = false;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    const json j = json::parse(line, nullptr, false);
    if (!j.is_object()) continue;
    if (j.contains("advertised")) {
      for (const auto& a : j["advertised"])
        if (a == "perception/utterance cdr nadine::Utterance omgidl") advertised_schema = true;
    }
    if (!j.contains("topic")) continue;
    if (j["topic"] == "perception/utterance") {
      ++utterances;
      CHECK(j["message"]["text"].get<std::string>().rfind("hello robot, line ", 0) == 0);
      CHECK(j["message"]["user_id"] == "u-7");
      CHECK(j["message"]["is_final"] == true);
    } else if (j["topic"] == "affect/state") {
      ++feelings;
      CHECK(j["message"]["mood"]["octant"] == "Relaxed");
      CHECK(j["message"]["emotion"]["label"] == "happiness");
    }
  }
  CHECK(advertised_schema);
  // The client's bad requests were answered, and changed nothing.
  CHECK(out.find("no channel 99999") != std::string::npos);
  CHECK(out.find("not a foxglove.websocket.v1 message") != std::string::npos);
  CHECK(out.find(R"(operation \"advertise\" is not offered)") != std::string::npos);  // as JSON prints it
  CHECK(utterances == 3);
  CHECK(feelings == 3);
  CHECK(out.find("\"done\":true") != std::string::npos);
  CHECK(bridge.stop() == 0);
}

TEST_CASE(
    "with a keystore the bridge serves wss:// to clients of the robot's CA; plaintext off loopback is "
    "refused") {
  require_npm_clients();
  // Plaintext stays on this host: a non-loopback address without a keystore never listens.
  for (const auto& flags :
       std::vector<std::vector<std::string>>{{"--listen", "0.0.0.0:0"}, {"--host", "10.1.2.3"}}) {
    std::vector<std::string> argv{bin("nadine-spy"), "foxglove", "--domain", domain()};
    argv.insert(argv.end(), flags.begin(), flags.end());
    Process refused(argv, "foxglove_refused.log");
    CHECK(refused.wait() == 2);
    INFO(refused.output());
    CHECK(refused.output().find(flags[0] + " " +
                                (flags[0] == "--host" ? flags[1] : std::string("0.0.0.0:0")) +
                                " is not a loopback address") != std::string::npos);
    CHECK(refused.output().find("--keystore") != std::string::npos);
  }

  // A keystore of the robot: the spy's own identity, a "robot" that may say and feel, a viewer.
  const fs::path keystore = scratch() / "keystore";
  nadine::security_tool::IssueOptions issue;
  issue.days = 2;
  REQUIRE(nadine::security_tool::init_keystore(keystore, issue));
  REQUIRE(nadine::security_tool::add_identity(
      keystore, "foxglove-test-robot",
      nadine::security_tool::Grants{{"perception/utterance", "affect/state"}, {}}, issue));
  REQUIRE(nadine::security_tool::add_identity(keystore, "foxglove-viewer", std::nullopt, issue));
  const fs::path other = scratch() / "other-keystore";  // another robot's CA
  REQUIRE(nadine::security_tool::init_keystore(other, issue));

  // The "robot" is secured too (DDS Security): the spy reads it as its read-only identity. It starts
  // first, so the participants' handshake runs while the refused clients below are tried.
  auto robot = ndds::Participant::create(
                   ndds::testing::test_domain(), "foxglove-test-robot",
                   nadine::security::identity_files(keystore, "foxglove-test-robot", true, "test"))
                   .value();
  auto talk = ndds::Publisher<nadine::Utterance>::create(robot, ndds::topics::kUtterance).value();
  auto mood = ndds::Publisher<nadine::AffectState>::create(robot, ndds::topics::kAffectState).value();
  Process bridge({bin("nadine-spy"), "foxglove", "--domain", domain(), "--keystore", keystore.string(),
                  "--listen", "127.0.0.1:0"},
                 "bridge_tls.log");
  std::smatch port;
  REQUIRE(eventually([&] {
    const std::string out = bridge.output();
    return std::regex_search(out, port, std::regex("wss://127\\.0\\.0\\.1:(\\d+)")) ||
           bridge.poll().has_value();
  }));
  INFO(bridge.output());
  REQUIRE_FALSE(bridge.poll().has_value());
  CHECK(bridge.output().find("TLS: identity nadine-spy") != std::string::npos);
  const std::string url = "wss://127.0.0.1:" + port[1].str();
  const auto viewer = nadine::security::identity_files(keystore, "foxglove-viewer", false, "test");

  // Without a client certificate, or with another CA's, no connection opens.
  auto run_client = [&](const std::string& ca, const std::string& cert, const std::string& key,
                        const std::string& log) {
    setenv("NADINE_WS_CA", ca.c_str(), 1);
    if (cert.empty())
      unsetenv("NADINE_WS_CERT");
    else
      setenv("NADINE_WS_CERT", cert.c_str(), 1);
    if (key.empty())
      unsetenv("NADINE_WS_KEY");
    else
      setenv("NADINE_WS_KEY", key.c_str(), 1);
    auto p = std::make_unique<Process>(std::vector<std::string>{"node", script("ws_client.cjs"), url,
                                                                "perception/utterance,affect/state", "3"},
                                       log);
    unsetenv("NADINE_WS_CA");
    unsetenv("NADINE_WS_CERT");
    unsetenv("NADINE_WS_KEY");
    return p;
  };
  {
    auto anonymous = run_client(viewer.identity_ca.string(), "", "", "wss_anonymous.log");
    CHECK(anonymous->wait() == 1);
    CHECK(anonymous->output().find("serverInfo") == std::string::npos);
    const auto stranger = nadine::security::identity_files(other, "operator", true, "test");
    auto foreign = run_client(viewer.identity_ca.string(), stranger.certificate.string(),
                              stranger.private_key.string(), "wss_foreign.log");
    CHECK(foreign->wait() == 1);
    CHECK(foreign->output().find("serverInfo") == std::string::npos);
    // A client that does not trust the spy's certificate (another CA) refuses the server.
    auto distrustful = run_client(stranger.identity_ca.string(), stranger.certificate.string(),
                                  stranger.private_key.string(), "wss_distrustful.log");
    CHECK(distrustful->wait() == 1);
    CHECK(distrustful->output().find("serverInfo") == std::string::npos);
  }

  // The viewer: the keystore's CA for the server, its own certificate for itself.
  auto client = run_client(viewer.identity_ca.string(), viewer.certificate.string(),
                           viewer.private_key.string(), "wss_client.log");
  // The bridge's readers exist once the client has subscribed; then the secured writers match them.
  INFO("the secured spy and the secured writers never matched (DDS Security discovery)");
  REQUIRE(talk->wait_for_matched(1, 120s));
  REQUIRE(mood->wait_for_matched(1, 120s));
  int i = 0;
  REQUIRE(eventually(
      [&] {
        if (client->poll().has_value()) return true;
        talk->write(utterance(i));
        mood->write(affect(i));
        ++i;
        std::this_thread::sleep_for(30ms);
        return false;
      },
      90s));
  const std::string out = client->output();
  INFO(out);
  REQUIRE(client->wait() == 0);
  int utterances = 0, feelings = 0;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    const json j = json::parse(line, nullptr, false);
    if (!j.is_object() || !j.contains("topic")) continue;
    if (j["topic"] == "perception/utterance") {
      ++utterances;
      CHECK(j["message"]["text"].get<std::string>().rfind("hello robot, line ", 0) == 0);
    } else if (j["topic"] == "affect/state") {
      ++feelings;
      CHECK(j["message"]["mood"]["octant"] == "Relaxed");
    }
  }
  CHECK(utterances == 3);
  CHECK(feelings == 3);
  CHECK(bridge.stop() == 0);
  // The three refused clients were counted (and why, as the TLS library says it).
  std::smatch refused;
  const std::string log = bridge.output();
  REQUIRE(std::regex_search(log, refused, std::regex("\\((\\d+) refused\\)")));
  CHECK(refused[1].str() == "3");
  CHECK(log.find("refused 3: TLS handshake failed") != std::string::npos);
}
