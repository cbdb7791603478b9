// The HTTP side: a real server on 127.0.0.1 port 0, read with cpp-httplib's client.
#include <catch2/catch.hpp>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <condition_variable>
#include <mutex>
#include <thread>

#include "nadine/dashboard/dashboard_server.h"

using json = nlohmann::json;
namespace d = nadine::dashboard;

namespace {

struct SseEvent {
  std::string id, type, data;
};

// Splits an SSE byte stream into events (blank-line separated; comment lines ignored).
class SseParser {
 public:
  std::vector<SseEvent> feed(const char* data, std::size_t size) {
    buffer_.append(data, size);
    std::vector<SseEvent> out;
    std::size_t end;
    while ((end = buffer_.find("\n\n")) != std::string::npos) {
      const std::string block = buffer_.substr(0, end);
      buffer_.erase(0, end + 2);
      SseEvent e;
      std::size_t start = 0;
      while (start <= block.size()) {
        std::size_t nl = block.find('\n', start);
        if (nl == std::string::npos) nl = block.size();
        const std::string line = block.substr(start, nl - start);
        if (line.rfind("id: ", 0) == 0) e.id = line.substr(4);
        if (line.rfind("event: ", 0) == 0) e.type = line.substr(7);
        if (line.rfind("data: ", 0) == 0) e.data = line.substr(6);
        start = nl + 1;
      }
      if (!e.type.empty()) out.push_back(std::move(e));
    }
    return out;
  }

 private:
  std::string buffer_;
};

}  // namespace

TEST_CASE("the server serves the page, the snapshot and 404s", "[dashboard][http]") {
  nadine::ManualClock clock(0);
  d::DashboardState state(d::DashboardConfig{}, clock);
  state.on_agent_status(d::AgentStatusEvent{"listening", "u-1", "s-1"});
  auto server = d::DashboardServer::start(state, d::ListenAddress{"127.0.0.1", 0});
  REQUIRE(server);
  REQUIRE((*server)->port() > 0);

  httplib::Client client("127.0.0.1", (*server)->port());
  client.set_read_timeout(10, 0);
  auto page = client.Get("/");
  REQUIRE(page);
  CHECK(page->status == 200);
  CHECK(page->get_header_value("Content-Type").find("text/html") == 0);
  CHECK(page->body == d::index_html());
  CHECK(page->body.find("id=\"mouth\"") != std::string::npos);
  CHECK(page->body.find("EventSource") != std::string::npos);
  // Self-contained: nothing is fetched from elsewhere.
  CHECK(page->body.find("src=\"http") == std::string::npos);
  CHECK(page->body.find("href=\"http") == std::string::npos);

  auto api = client.Get("/api/state");
  REQUIRE(api);
  CHECK(api->status == 200);
  const json snapshot = json::parse(api->body);
  CHECK(snapshot["agent"]["state"] == "listening");
  CHECK(snapshot["seq"] == 1);

  auto missing = client.Get("/nothing-here");
  REQUIRE(missing);
  CHECK(missing->status == 404);
}

TEST_CASE("/api/face/<user>.jpg serves the person's face crop, 404 before there is one", "[dashboard][http]") {
  nadine::ManualClock clock(0);
  d::DashboardState state(d::DashboardConfig{}, clock);
  d::FaceCrops crops(clock);
  auto server = d::DashboardServer::start(state, d::ListenAddress{"127.0.0.1", 0}, &crops);
  REQUIRE(server);
  httplib::Client client("127.0.0.1", (*server)->port());
  auto missing = client.Get("/api/face/u-1.jpg");
  REQUIRE(missing);
  CHECK(missing->status == 404);

  // A grey 64x64 camera frame with u-1's face box on it.
  crops.on_frame(0, 7, "gray8", 64, 64, std::vector<std::uint8_t>(64 * 64, 128));
  crops.on_faces(0, 7, {{"u-1", 16, 16, 32, 32}});
  auto face = client.Get("/api/face/u-1.jpg");
  REQUIRE(face);
  CHECK(face->status == 200);
  CHECK(face->get_header_value("Content-Type") == "image/jpeg");
  REQUIRE(face->body.size() > 2);
  CHECK(static_cast<unsigned char>(face->body[0]) == 0xFF);  // JPEG SOI marker
  CHECK(static_cast<unsigned char>(face->body[1]) == 0xD8);
  auto bad = client.Get("/api/face/..%2Fetc.jpg");
  REQUIRE(bad);
  CHECK(bad->status == 404);
}

TEST_CASE("a port in use is a clear error", "[dashboard][http]") {
  nadine::ManualClock clock(0);
  d::DashboardState state(d::DashboardConfig{}, clock);
  auto first = d::DashboardServer::start(state, d::ListenAddress{"127.0.0.1", 0});
  REQUIRE(first);
  auto second = d::DashboardServer::start(state, d::ListenAddress{"127.0.0.1", (*first)->port()});
  REQUIRE_FALSE(second);
  CHECK(second.error().message.find("cannot listen") != std::string::npos);
}

TEST_CASE("/events streams a snapshot, then the incremental events in order", "[dashboard][http]") {
  nadine::ManualClock clock(0);
  d::DashboardConfig config;
  config.face_event_ms = 0;
  d::DashboardState state(config, clock);
  state.on_utterance(d::UtteranceEvent{"utt-1", "u-1", "hello", 1, true});
  auto server = d::DashboardServer::start(state, d::ListenAddress{"127.0.0.1", 0});
  REQUIRE(server);

  std::mutex mutex;
  std::condition_variable changed;
  std::vector<SseEvent> received;
  std::string content_type;
  std::thread reader([&] {
    httplib::Client client("127.0.0.1", (*server)->port());
    client.set_read_timeout(20, 0);
    SseParser parser;
    client.Get(
        "/events",
        [&](const httplib::Response& res) {
          std::lock_guard lock(mutex);
          content_type = res.get_header_value("Content-Type");
          return true;
        },
        [&](const char* data, std::size_t size) {
          std::lock_guard lock(mutex);
          for (SseEvent& e : parser.feed(data, size)) received.push_back(std::move(e));
          changed.notify_all();
          return received.size() < 4;  // snapshot + 3 pushed events, then hang up
        });
  });
  auto wait_for = [&](std::size_t n) {
    std::unique_lock lock(mutex);
    return changed.wait_for(lock, std::chrono::seconds(20), [&] { return received.size() >= n; });
  };

  REQUIRE(wait_for(1));
  {
    std::lock_guard lock(mutex);
    CHECK(content_type.find("text/event-stream") == 0);
    CHECK(received[0].type == "snapshot");
    const json snapshot = json::parse(received[0].data);
    CHECK(snapshot["chat"][0]["text"] == "hello");
    CHECK(received[0].id == std::to_string(state.last_seq()));
  }
  state.on_animation_frame({{"jaw_open", 0.7}});
  d::ResponseEvent r;
  r.response_id = "resp-1";
  r.text = "Hi there";
  r.is_last_segment = true;
  state.on_response(r);
  state.on_affect(d::AffectEvent{0.2, 0.1, 0.0, "Exuberant", "slightly", "happiness", 0.4});
  REQUIRE(wait_for(4));
  reader.join();

  REQUIRE(received.size() == 4);
  CHECK(received[1].type == "face");
  CHECK(json::parse(received[1].data)["channels"]["jaw_open"].get<double>() == Approx(0.7));
  CHECK(received[2].type == "chat");
  CHECK(json::parse(received[2].data)["text"] == "Hi there");
  CHECK(received[3].type == "mood");
  CHECK(json::parse(received[3].data)["point"]["p"].get<double>() == Approx(0.2));
  CHECK(std::stoull(received[1].id) + 1 == std::stoull(received[2].id));
}

TEST_CASE("stop() ends open event streams", "[dashboard][http]") {
  nadine::ManualClock clock(0);
  d::DashboardState state(d::DashboardConfig{}, clock);
  auto server = d::DashboardServer::start(state, d::ListenAddress{"127.0.0.1", 0});
  REQUIRE(server);
  std::mutex mutex;
  std::condition_variable changed;
  bool got_snapshot = false;
  std::thread reader([&] {
    httplib::Client client("127.0.0.1", (*server)->port());
    client.set_read_timeout(20, 0);
    SseParser parser;
    client.Get("/events", [&](const char* data, std::size_t size) {
      std::lock_guard lock(mutex);
      if (!parser.feed(data, size).empty()) got_snapshot = true;
      changed.notify_all();
      return true;  // keep reading until the server ends the stream
    });
  });
  {
    std::unique_lock lock(mutex);
    REQUIRE(changed.wait_for(lock, std::chrono::seconds(20), [&] { return got_snapshot; }));
  }
  (*server)->stop();  // must return although a client still listens
  reader.join();
  SUCCEED("the stream ended");
}
