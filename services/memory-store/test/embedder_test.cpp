#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "nadine/common/log.h"
#include "nadine/memory/embedder.h"

using namespace nadine::memory;
using nadine::ManualClock;
using nadine::Nanos;

namespace {
// Records each wait and moves a manual clock instead of sleeping.
class RecordingSleeper final : public nadine::http::Sleeper {
 public:
  explicit RecordingSleeper(ManualClock& clock) : clock_(clock) {}
  bool sleep_for(Nanos duration, const nadine::CancelToken& cancel) override {
    delays.push_back(duration);
    clock_.advance(duration);
    return !cancel.cancelled();
  }
  std::vector<Nanos> delays;

 private:
  ManualClock& clock_;
};
}  // namespace

namespace {
double dot(const Vector& a, const Vector& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

std::string fixture(const std::string& name) {
  std::ifstream in(std::string(NADINE_SHARED_DIR) + "/data/fixtures/" + name);
  REQUIRE(in.good());
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A scripted OpenAI-compatible server on 127.0.0.1 with an OS-chosen port.
struct FakeEmbeddingsServer {
  httplib::Server server;
  int port = 0;
  std::thread thread;
  std::atomic<int> requests{0};
  std::atomic<int> fail_first{0};
  std::atomic<int> fail_status{429};
  std::string retry_after_ms;  // sent with each failure when set (guarded by mu)
  std::string last_auth;
  std::string last_body;
  std::mutex mu;

  explicit FakeEmbeddingsServer(std::string body) {
    server.Post("/v1/embeddings", [this, body](const httplib::Request& req, httplib::Response& res) {
      ++requests;
      {
        std::lock_guard lock(mu);
        last_auth = req.get_header_value("Authorization");
        last_body = req.body;
      }
      if (fail_first > 0) {
        --fail_first;
        res.status = fail_status;
        std::lock_guard lock(mu);
        if (!retry_after_ms.empty()) res.set_header("retry-after-ms", retry_after_ms);
        res.set_content(fixture("openai_error_429_rate_limit_tokens.json"), "application/json");
        return;
      }
      res.set_content(body, "application/json");
    });
    port = server.bind_to_any_port("127.0.0.1");
    thread = std::thread([this] { server.listen_after_bind(); });
  }
  ~FakeEmbeddingsServer() {
    server.stop();
    thread.join();
  }
};
}  // namespace

TEST_CASE("hashed embedder is deterministic and normalised", "[embedder]") {
  auto e1 = make_hashed_embedder();
  auto e2 = make_hashed_embedder();
  CHECK(e1->id() == e2->id());
  auto a = e1->embed({"Caroline went to the LGBTQ support group on Sunday."});
  auto b = e2->embed({"Caroline went to the LGBTQ support group on Sunday."});
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK((*a)[0] == (*b)[0]);  // same bytes
  CHECK(std::abs(dot((*a)[0], (*a)[0]) - 1.0) < 1e-5);
  CHECK(static_cast<int>((*a)[0].size()) == e1->dim());
}

TEST_CASE("hashed embedder: related texts are closer than unrelated ones, typos still match", "[embedder]") {
  auto e = make_hashed_embedder();
  auto v = e->embed({"My daughter Lin loves painting sunsets", "Lin, my daughter, painted a sunset",
                     "The quarterly tax report is due on Friday", "My dauhgter Lin loves paintings"});
  REQUIRE(v.ok());
  CHECK(dot((*v)[0], (*v)[1]) > dot((*v)[0], (*v)[2]) + 0.1);
  CHECK(dot((*v)[0], (*v)[3]) > dot((*v)[0], (*v)[2]) + 0.1);
}

TEST_CASE("hashed embedder id changes with its parameters", "[embedder]") {
  HashedEmbedderOptions o;
  const auto base = make_hashed_embedder(o)->id();
  o.dim = 128;
  CHECK(make_hashed_embedder(o)->id() != base);
  o = {};
  o.chargram_weight = 0.2;  // the default is 0.8
  CHECK(make_hashed_embedder(o)->id() != base);
  CHECK(base.rfind("hash-tfidf-v1;d=512;", 0) == 0);
}

TEST_CASE("embeddings response parser sorts by index and checks dimensions", "[embedder]") {
  const std::string body = fixture("openai_embeddings_response_trimmed.json");
  auto ok = parse_embeddings_response(body, 5, 2);
  REQUIRE(ok.ok());
  CHECK(ok->size() == 2);
  CHECK(std::abs(dot((*ok)[0], (*ok)[0]) - 1.0) < 1e-5);
  auto j = nlohmann::json::parse(body);
  std::swap(j["data"][0], j["data"][1]);
  auto swapped = parse_embeddings_response(j.dump(), 5, 2);
  REQUIRE(swapped.ok());
  CHECK((*swapped)[0] == (*ok)[0]);
  auto wrong_dim = parse_embeddings_response(body, 6, 2);
  REQUIRE_FALSE(wrong_dim.ok());
  CHECK(wrong_dim.error().message.find("dimension 5") != std::string::npos);
  CHECK_FALSE(parse_embeddings_response("not json", 5, 2).ok());
  CHECK_FALSE(parse_embeddings_response(body, 5, 3).ok());
}

TEST_CASE("openai embedder talks to an OpenAI-compatible server, retries a 429, never logs the key", "[embedder]") {
  FakeEmbeddingsServer server(fixture("openai_embeddings_response_trimmed.json"));
  server.fail_first = 1;
  OpenAiEmbedderOptions o;
  o.base_url = "http://127.0.0.1:" + std::to_string(server.port);
  o.model = "text-embedding-3-small";
  o.dim = 5;
  o.api_key = "sk-test-secret-123";
  o.retry_backoff_ms = 0;
  ::unsetenv("NADINE_EMBED_URL");
  auto e = make_openai_embedder(o);
  REQUIRE(e.ok());
  CHECK((*e)->id() == "openai-compat;url=" + o.base_url + ";model=text-embedding-3-small;dim=5");
  auto v = (*e)->embed({"hello", ""});
  REQUIRE(v.ok());
  CHECK(v->size() == 2);
  CHECK(server.requests == 2);
  {
    std::lock_guard lock(server.mu);
    CHECK(server.last_auth == "Bearer sk-test-secret-123");
    auto body = nlohmann::json::parse(server.last_body);
    CHECK(body["input"][1] == " ");  // empty strings are not allowed by the API
    CHECK(body["encoding_format"] == "float");
  }
  CHECK(nadine::log::mask_secrets("key sk-test-secret-123") == "key ***");
}

TEST_CASE("openai embedder reports an unreachable server as unavailable", "[embedder]") {
  OpenAiEmbedderOptions o;
  {
    // A port the OS picked for us and that nobody listens on any more.
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
    socklen_t len = sizeof addr;
    REQUIRE(::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0);
    ::close(fd);
    o.base_url = "http://127.0.0.1:" + std::to_string(ntohs(addr.sin_port));
  }
  o.dim = 5;
  o.max_attempts = 2;
  o.retry_backoff_ms = 0;
  o.timeout_ms = 2000;
  auto e = make_openai_embedder(o);
  REQUIRE(e.ok());
  auto v = (*e)->embed({"hello"});
  REQUIRE_FALSE(v.ok());
  CHECK(v.error().code == nadine::ErrorCode::kUnavailable);
}

TEST_CASE("openai embedder waits between attempts through its sleeper: back-off, then what the server advises",
          "[embedder]") {
  FakeEmbeddingsServer server(fixture("openai_embeddings_response_trimmed.json"));
  ::unsetenv("NADINE_EMBED_URL");
  ManualClock clock;
  RecordingSleeper sleeper(clock);
  OpenAiEmbedderOptions o;
  o.base_url = "http://127.0.0.1:" + std::to_string(server.port);
  o.dim = 5;
  o.max_attempts = 3;
  o.retry_backoff_ms = 500;
  o.sleeper = &sleeper;
  auto e = make_openai_embedder(o).value();

  // Two 503s without advice: the back-off of the first and second retry (0.5 s and 1 s, less up
  // to a quarter of jitter), never a real sleep.
  server.fail_status = 503;
  server.fail_first = 2;
  REQUIRE(e->embed({"hello", "again"}).ok());
  CHECK(server.requests == 3);
  REQUIRE(sleeper.delays.size() == 2);
  CHECK(sleeper.delays[0] <= nadine::millis(500));
  CHECK(sleeper.delays[0] >= nadine::millis(375));
  CHECK(sleeper.delays[1] <= nadine::millis(1000));
  CHECK(sleeper.delays[1] >= nadine::millis(750));

  // A 429 that says retry-after-ms 2500: that long, not the shorter back-off.
  sleeper.delays.clear();
  server.fail_status = 429;
  {
    std::lock_guard lock(server.mu);
    server.retry_after_ms = "2500";
  }
  server.fail_first = 1;
  REQUIRE(e->embed({"hello", "again"}).ok());
  REQUIRE(sleeper.delays.size() == 1);
  CHECK(sleeper.delays[0] == nadine::millis(2500));

  // Out of attempts: the last error, after max_attempts - 1 waits.
  sleeper.delays.clear();
  {
    std::lock_guard lock(server.mu);
    server.retry_after_ms.clear();
  }
  server.fail_first = 5;
  auto failed = e->embed({"hello", "again"});
  REQUIRE_FALSE(failed.ok());
  CHECK(failed.error().code == nadine::ErrorCode::kUnavailable);
  CHECK(failed.error().message.find("HTTP 429") != std::string::npos);
  CHECK(sleeper.delays.size() == 2);

  // A 400 is not retried at all.
  sleeper.delays.clear();
  server.fail_status = 400;
  server.fail_first = 1;
  auto refused = e->embed({"hello", "again"});
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().code == nadine::ErrorCode::kRejected);
  CHECK(sleeper.delays.empty());
}
