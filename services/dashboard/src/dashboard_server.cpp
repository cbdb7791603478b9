#include "nadine/dashboard/dashboard_server.h"

#include <httplib.h>

#include <chrono>

namespace nadine::dashboard {
namespace {

constexpr auto kKeepAlive = std::chrono::milliseconds(1000);

std::string sse_frame(std::uint64_t seq, const std::string& type, const std::string& data) {
  std::string out;
  out.reserve(data.size() + type.size() + 32);
  out += "id: " + std::to_string(seq) + "\n";
  out += "event: " + type + "\n";
  out += "data: " + data + "\n\n";  // the JSON is one line, so one data field
  return out;
}

bool write(httplib::DataSink& sink, const std::string& text) { return sink.write(text.data(), text.size()); }

}  // namespace

struct DashboardServer::Impl {
  httplib::Server server;
  std::atomic<bool> listen_returned{false};
};

DashboardServer::DashboardServer(DashboardState& state) : state_(state), impl_(std::make_unique<Impl>()) {}

DashboardServer::~DashboardServer() { stop(); }

void DashboardServer::stop() {
  if (stopping_.exchange(true)) {
    if (thread_.joinable()) thread_.join();
    return;
  }
  state_.wake();  // SSE writers notice stopping_ at once
  impl_->server.stop();
  if (thread_.joinable()) thread_.join();
}

Result<std::unique_ptr<DashboardServer>> DashboardServer::start(DashboardState& state, const ListenAddress& address,
                                                                const FaceCrops* crops) {
  std::unique_ptr<DashboardServer> self(new DashboardServer(state));
  DashboardServer* raw = self.get();
  httplib::Server& server = self->impl_->server;

  // httplib's default adds SO_REUSEPORT, which lets a second dashboard share the port silently;
  // keep SO_REUSEADDR only (quick restarts) so a busy port is an error.
  server.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, reinterpret_cast<const void*>(&yes), sizeof(yes));
  });
  server.Get("/", [](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(index_html(), "text/html; charset=utf-8");
  });
  if (crops) {
    server.Get(R"(/api/face/([A-Za-z0-9_.-]{1,11})\.jpg)", [crops](const httplib::Request& req, httplib::Response& res) {
      res.set_header("Cache-Control", "no-store");
      if (auto jpeg = crops->jpeg_of(req.matches[1].str())) {
        res.set_content(*jpeg, "image/jpeg");
      } else {
        res.status = 404;
        res.set_content("no face of this person yet", "text/plain");
      }
    });
  }
  server.Get("/api/state", [raw](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(raw->state_.snapshot_json(), "application/json");
  });
  server.Get("/events", [raw](const httplib::Request& req, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Accel-Buffering", "no");
    std::uint64_t resume_after = 0;
    bool resume = false;
    if (req.has_header("Last-Event-ID")) {
      try {
        resume_after = std::stoull(req.get_header_value("Last-Event-ID"));
        resume = true;
      } catch (const std::exception&) {
        resume = false;  // a malformed id: start over with a snapshot
      }
    }
    auto cursor = std::make_shared<std::uint64_t>(resume_after);
    auto need_snapshot = std::make_shared<bool>(!resume);
    res.set_chunked_content_provider(
        "text/event-stream", [raw, cursor, need_snapshot](std::size_t, httplib::DataSink& sink) {
          DashboardState& state = raw->state_;
          if (raw->stopping_) return false;
          if (*need_snapshot) {
            // The seq is read before the snapshot, so no event can fall between the two.
            const std::uint64_t seq = state.last_seq();
            const std::string snapshot = state.snapshot_json();
            *cursor = seq;
            *need_snapshot = false;
            return write(sink, "retry: 1000\n\n") && write(sink, sse_frame(seq, "snapshot", snapshot));
          }
          state.wait_for_events(*cursor, kKeepAlive);
          if (raw->stopping_) return false;
          auto events = state.events_since(*cursor);
          if (!events) {  // lagged behind the ring: start over
            *need_snapshot = true;
            return true;
          }
          if (events->empty()) return write(sink, ": keep-alive\n\n");
          for (const DashboardEvent& e : *events) {
            if (!write(sink, sse_frame(e.seq, e.type, e.json))) return false;
            *cursor = e.seq;
          }
          return true;
        });
  });

  const int port = address.port == 0 ? server.bind_to_any_port(address.host)
                                     : (server.bind_to_port(address.host, address.port) ? address.port : -1);
  if (port <= 0) {
    return make_error(ErrorCode::kUnavailable,
                      "cannot listen on " + address.host + ":" + std::to_string(address.port));
  }
  self->host_ = address.host;
  self->port_ = port;
  self->thread_ = std::thread([raw] {
    raw->impl_->server.listen_after_bind();
    raw->impl_->listen_returned = true;
  });
  // stop() is a no-op on a server that is not running yet, so do not hand it out before that.
  while (!server.is_running() && !self->impl_->listen_returned) std::this_thread::yield();
  return self;
}

}  // namespace nadine::dashboard
