// The OpenAI-compatible backend against a local cpp-httplib server (127.0.0.1, port from the OS)
// that replays the recorded replies in shared/data/fixtures.
#include <catch2/catch.hpp>
#include <httplib.h>

#include <condition_variable>
#include <fstream>
#include <future>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "nadine/audio/wav_file.h"
#include "test_audio.h"

using namespace nadine;
using namespace nadine::asr;

namespace {

std::string fixture(const std::string& name) {
  std::ifstream in(std::string(NADINE_SHARED_DIR) + "/data/fixtures/" + name);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The docs excerpt elides its other segments with a "..." line; without it (and the comma before
// it), it is valid JSON with one segment.
std::string segments_fixture() {
  std::istringstream in(fixture("openai_transcription_verbose_json_segments_docs_excerpt.txt"));
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.find("...") != std::string::npos) {
      const auto comma = out.find_last_of(',');
      if (comma != std::string::npos) out.erase(comma, 1);
      continue;
    }
    out += line + "\n";
  }
  return out;
}

struct Request {
  std::string authorization, model, language, response_format, filename, content_type, file;
};

class ReplayServer {
 public:
  ReplayServer() {
    server_.Post("/v1/audio/transcriptions", [this](const httplib::Request& req, httplib::Response& res) {
      Request r;
      r.authorization = req.get_header_value("Authorization");
      if (req.has_file("model")) r.model = req.get_file_value("model").content;
      if (req.has_file("language")) r.language = req.get_file_value("language").content;
      if (req.has_file("response_format")) r.response_format = req.get_file_value("response_format").content;
      if (req.has_file("file")) {
        const auto f = req.get_file_value("file");
        r.filename = f.filename;
        r.content_type = f.content_type;
        r.file = f.content;
      }
      {
        std::lock_guard lock(mutex_);
        requests_.push_back(r);
      }
      if (hold_) {
        std::unique_lock lock(mutex_);
        released_.wait(lock, [this] { return !hold_; });
      }
      res.status = status_;
      res.set_content(body_, "application/json");
    });
    port_ = server_.bind_to_any_port("127.0.0.1");  // bound and listening: no start-up race
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    // stop() before the accept loop runs is lost and the loop then never ends: wait for it.
    while (!server_.is_running()) std::this_thread::yield();
  }
  ~ReplayServer() {
    release();
    server_.stop();
    thread_.join();
  }
  void reply(int status, std::string body) {
    status_ = status;
    body_ = std::move(body);
  }
  void hold() { hold_ = true; }
  void release() {
    {
      std::lock_guard lock(mutex_);
      hold_ = false;
    }
    released_.notify_all();
  }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  std::vector<Request> requests() {
    std::lock_guard lock(mutex_);
    return requests_;
  }

 private:
  httplib::Server server_;
  int port_ = 0;
  std::thread thread_;
  int status_ = 200;
  std::string body_;
  bool hold_ = false;
  std::mutex mutex_;
  std::condition_variable released_;
  std::vector<Request> requests_;
};

HttpAsrConfig config_for(const ReplayServer& server) {
  HttpAsrConfig c;
  c.url = server.url();
  c.timeout_ms = 5000;
  return c;
}

std::vector<float> tone(std::size_t n) {
  std::vector<float> s(n);
  for (std::size_t i = 0; i < n; ++i) s[i] = static_cast<float>(8000 * std::sin(i * 0.05));
  return s;
}

}  // namespace

TEST_CASE("the utterance is posted as a 16 kHz WAV with model and key, the reply's text returned", "[http]") {
  ReplayServer server;
  server.reply(200, fixture("openai_transcription_json_docs.json"));
  auto backend = make_http_backend(config_for(server), "sk-test-secret");
  const auto audio = tone(16000);
  auto result = transcribe(*backend, audio);
  REQUIRE(result.ok());
  CHECK(result->text.rfind("Imagine the wildest idea that you've ever had", 0) == 0);
  CHECK(result->confidence == 1.0);  // plain json carries no confidence
  CHECK(result->backend == "http");
  const auto requests = server.requests();
  REQUIRE(requests.size() == 1);
  CHECK(requests[0].authorization == "Bearer sk-test-secret");
  CHECK(requests[0].model == "whisper-1");
  CHECK(requests[0].language == "en");
  CHECK(requests[0].response_format == "json");
  CHECK(requests[0].filename == "utterance.wav");
  CHECK(requests[0].content_type == "audio/wav");
  auto wav = audio::parse_wav(requests[0].file);
  REQUIRE(wav.ok());
  CHECK(wav->format == audio::AudioFormat{16000, 1});
  CHECK(wav->frames() == audio.size());
  CHECK(wav->samples[100] == static_cast<std::int16_t>(std::lround(audio[100])));
}

TEST_CASE("no key, no Authorization header (local whisper.cpp servers)", "[http]") {
  ReplayServer server;
  server.reply(200, fixture("openai_transcription_verbose_json.json"));
  auto backend = make_http_backend(config_for(server), "");
  auto result = transcribe(*backend, tone(3200));
  REQUIRE(result.ok());
  CHECK(result->text.rfind("Galileo was an American robotic space program", 0) == 0);
  CHECK(server.requests().at(0).authorization.empty());
}

TEST_CASE("verbose_json segment log-probabilities become the confidence", "[http]") {
  ReplayServer server;
  const std::string body = segments_fixture();
  REQUIRE_FALSE(nlohmann::json::parse(body, nullptr, false).is_discarded());
  server.reply(200, body);
  auto c = config_for(server);
  c.response_format = "verbose_json";
  auto result = transcribe(*make_http_backend(c, ""), tone(3200));
  REQUIRE(result.ok());
  CHECK(result->text.rfind("The beach was a popular spot", 0) == 0);
  CHECK(result->confidence == Approx(std::exp(-0.2860786020755768)));
  CHECK(server.requests().at(0).response_format == "verbose_json");
}

TEST_CASE("HTTP errors become Result errors that name the cause but never the key", "[http]") {
  ReplayServer server;
  auto c = config_for(server);
  auto backend = make_http_backend(c, "sk-very-secret-key");
  SECTION("401 is rejected and points at the key variable") {
    server.reply(401, R"({"error":{"message":"Incorrect API key provided","type":"invalid_request_error"}})");
    auto r = transcribe(*backend, tone(320));
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().code == ErrorCode::kRejected);
    CHECK(r.error().message.find("OPENAI_API_KEY") != std::string::npos);
    CHECK(r.error().message.find("Incorrect API key provided") != std::string::npos);
    CHECK(r.error().message.find("sk-very-secret-key") == std::string::npos);
  }
  SECTION("429 quota is rejected with the server's words") {
    server.reply(429, fixture("openai_error_429_insufficient_quota.json"));
    auto r = transcribe(*backend, tone(320));
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().code == ErrorCode::kRejected);
    CHECK(r.error().message.find("quota") != std::string::npos);
  }
  SECTION("500 is unavailable") {
    server.reply(500, "internal error");
    auto r = transcribe(*backend, tone(320));
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().code == ErrorCode::kUnavailable);
  }
  SECTION("a reply without text is malformed") {
    server.reply(200, R"({"result": "hello"})");
    auto r = transcribe(*backend, tone(320));
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().code == ErrorCode::kMalformed);
  }
}

TEST_CASE("a server that does not answer in time is a timeout", "[http]") {
  ReplayServer server;
  server.reply(200, fixture("openai_transcription_json_docs.json"));
  server.hold();  // the handler waits until the test releases it, so the client must give up
  auto c = config_for(server);
  c.timeout_ms = 300;
  auto r = transcribe(*make_http_backend(c, ""), tone(320));
  server.release();
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().code == ErrorCode::kTimeout);
}

TEST_CASE("nobody listening is unavailable", "[http]") {
  std::string url;
  {
    ReplayServer gone;
    url = gone.url();
  }
  HttpAsrConfig c;
  c.url = url;
  auto r = transcribe(*make_http_backend(c, ""), tone(320));
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().code == ErrorCode::kUnavailable);
}

TEST_CASE("when the server fails, pocketsphinx transcribes the same audio with low confidence", "[http][pocketsphinx]") {
  auto raw = audio::read_raw_file("/usr/share/pocketsphinx/test/data/goforward.raw", {16000, 1});
  auto fallback = make_pocketsphinx_backend(PocketsphinxConfig{});
  if (!raw || !fallback) {
    WARN("skipped: pocketsphinx models or test data missing");
    return;
  }
  ReplayServer server;
  server.reply(503, "overloaded");
  auto backend = make_fallback_backend(make_http_backend(config_for(server), ""), std::move(fallback).value(), 0.3);
  std::vector<float> audio(raw->samples.begin(), raw->samples.end());
  auto r = transcribe(*backend, audio);
  REQUIRE(r.ok());
  CHECK(r->text == "go forward ten meters");
  CHECK(r->backend == "pocketsphinx (fallback)");
  CHECK(r->confidence <= 0.3);
}

TEST_CASE("the pipeline with the http backend sends each finished turn once", "[http][pipeline]") {
  ReplayServer server;
  server.reply(200, R"({"text": " What is your name?"})");
  AsrConfig c;
  c.backend = "http";
  c.http.url = server.url();
  c.http.fallback = "none";
  c.partial_interval_ms = 0;
  auto made = AsrPipeline::create(c, "web");
  REQUIRE(made.ok());
  std::mt19937 rng(1);
  audio::PcmAudio a;
  a.format = {16000, 1};
  test::append_noise(a, 0.5, -70, rng);
  std::normal_distribution<double> loud(0.0, 3000.0);
  for (int i = 0; i < 16000; ++i) a.samples.push_back(static_cast<std::int16_t>(loud(rng)));
  test::append_noise(a, 1.0, -70, rng);
  const auto run = test::play(**made, a);
  REQUIRE(run.finals.size() == 1);
  CHECK(run.finals[0].text == "What is your name?");
  CHECK(run.finals[0].backend == "http");
  REQUIRE(server.requests().size() == 1);
  auto wav = audio::parse_wav(server.requests()[0].file);
  REQUIRE(wav.ok());
  CHECK(wav->seconds() == Approx(0.3 + 1.0 + 0.6).margin(0.021));  // pre-roll + speech + end silence
}
