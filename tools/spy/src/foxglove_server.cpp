// websocketpp on standalone asio (libasio-dev): no Boost needed.
#define ASIO_STANDALONE
#include "nadine/spy/foxglove_server.h"

#include <asio/ssl.hpp>
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>
#include <websocketpp/config/asio.hpp>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

namespace nadine::spy {

namespace {
constexpr const char* kSubprotocol = "foxglove.websocket.v1";
using Handle = websocketpp::connection_hdl;
using nlohmann::json;

void put_le(std::string& out, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
}  // namespace

struct FoxgloveServer::Impl {
  virtual ~Impl() = default;
  virtual std::uint16_t port() const = 0;
  virtual bool tls() const = 0;
  virtual void set_first_subscriber(std::function<void(std::uint32_t)> callback) = 0;
  virtual void publish(std::uint32_t channel_id, std::uint64_t receive_time_ns, std::string_view payload) = 0;
  virtual FoxgloveStats stats() const = 0;
  virtual void stop() = 0;
};

namespace {

// The protocol over one of websocketpp's configurations: asio (ws://) or asio_tls (wss://).
template <class Config>
struct ServerImpl final : FoxgloveServer::Impl {
  using Server = websocketpp::server<Config>;
  static constexpr bool kTls = !std::is_same_v<Config, websocketpp::config::asio>;
  FoxgloveServerOptions options;
  std::vector<FoxgloveChannel> channels;
  std::map<std::uint32_t, std::size_t> channel_index;
  Server server;
  std::thread thread;
  std::uint16_t bound_port = 0;
  std::shared_ptr<asio::ssl::context> tls_context;
  mutable std::mutex mutex;
  // Per connection: subscription id -> channel id.
  std::map<Handle, std::map<std::uint32_t, std::uint32_t>, std::owner_less<Handle>> clients;
  std::set<std::uint32_t> ever_subscribed;
  std::function<void(std::uint32_t)> first_subscriber;
  FoxgloveStats counters;
  std::atomic<bool> stopped{false};

  std::uint16_t port() const override { return bound_port; }
  bool tls() const override { return kTls; }
  void set_first_subscriber(std::function<void(std::uint32_t)> callback) override {
    std::lock_guard lock(mutex);
    first_subscriber = std::move(callback);
  }
  FoxgloveStats stats() const override {
    std::lock_guard lock(mutex);
    return counters;
  }

  void send_text(Handle h, const json& message) {
    websocketpp::lib::error_code ec;
    server.send(h, message.dump(), websocketpp::frame::opcode::text, ec);
  }
  void status(Handle h, int level, const std::string& message) {
    send_text(h, {{"op", "status"}, {"level", level}, {"message", message}});
  }

  void on_open(Handle h) {
    {
      std::lock_guard lock(mutex);
      clients[h];
      ++counters.clients;
    }
    send_text(h,
              {{"op", "serverInfo"},
               {"name", options.name},
               {"capabilities", json::array()},
               {"supportedEncodings", json::array()},
               {"metadata", json::object()},
               {"sessionId", std::to_string(std::chrono::system_clock::now().time_since_epoch().count())}});
    json advertised = json::array();
    for (const auto& c : channels) {
      advertised.push_back({{"id", c.id},
                            {"topic", c.topic},
                            {"encoding", c.encoding},
                            {"schemaName", c.schema_name},
                            {"schema", c.schema},
                            {"schemaEncoding", c.schema_encoding}});
    }
    send_text(h, {{"op", "advertise"}, {"channels", advertised}});
  }

  void on_close(Handle h) {
    std::lock_guard lock(mutex);
    clients.erase(h);
  }

  // Every client message is checked; a bad one gets a status reply and changes nothing.
  void on_message(Handle h, typename Server::message_ptr message) {
    if (message->get_opcode() != websocketpp::frame::opcode::text) {
      status(h, 2, "client publishing is not offered by this server");
      return;
    }
    json m = json::parse(message->get_payload(), nullptr, false);
    if (!m.is_object() || !m.contains("op") || !m["op"].is_string()) {
      status(h, 2, "not a foxglove.websocket.v1 message (a JSON object with \"op\")");
      return;
    }
    const std::string op = m["op"].get<std::string>();
    std::vector<std::uint32_t> first_time;
    if (op == "subscribe") {
      if (!m.contains("subscriptions") || !m["subscriptions"].is_array()) {
        status(h, 2, "subscribe needs \"subscriptions\": [{id, channelId}]");
        return;
      }
      std::lock_guard lock(mutex);
      auto& subs = clients[h];
      for (const auto& s : m["subscriptions"]) {
        if (!s.is_object() || !s.contains("id") || !s.contains("channelId") ||
            !s["id"].is_number_unsigned() || !s["channelId"].is_number_unsigned()) {
          status(h, 2, "a subscription needs unsigned \"id\" and \"channelId\"");
          continue;
        }
        const auto id = s["id"].get<std::uint32_t>();
        const auto channel = s["channelId"].get<std::uint32_t>();
        if (!channel_index.count(channel)) {
          status(h, 2, "no channel " + std::to_string(channel));
          continue;
        }
        if (subs.count(id)) {
          status(h, 2, "subscription id " + std::to_string(id) + " is in use");
          continue;
        }
        subs[id] = channel;
        if (ever_subscribed.insert(channel).second) first_time.push_back(channel);
      }
    } else if (op == "unsubscribe") {
      if (!m.contains("subscriptionIds") || !m["subscriptionIds"].is_array()) {
        status(h, 2, "unsubscribe needs \"subscriptionIds\"");
        return;
      }
      std::lock_guard lock(mutex);
      auto& subs = clients[h];
      for (const auto& id : m["subscriptionIds"]) {
        if (id.is_number_unsigned()) subs.erase(id.get<std::uint32_t>());
      }
    } else {
      status(h, 2, "operation \"" + op + "\" is not offered by this server");
      return;
    }
    if (first_subscriber) {
      for (const auto c : first_time) first_subscriber(c);
    }
  }

  bool validate(Handle h) {
    auto con = server.get_con_from_hdl(h);
    for (const auto& p : con->get_requested_subprotocols()) {
      if (p == kSubprotocol) {
        con->select_subprotocol(kSubprotocol);
        return true;
      }
    }
    con->set_status(websocketpp::http::status_code::bad_request);
    return false;
  }

  void on_fail(Handle h) {
    websocketpp::lib::error_code ec;
    auto con = server.get_con_from_hdl(h, ec);
    const std::string reason = ec || !con ? "unknown" : con->get_ec().message();
    std::lock_guard lock(mutex);
    clients.erase(h);
    if (stopped.load()) return;  // the pending accept that stop() aborts is no client
    ++counters.refused;
    ++counters.refusal_reasons[reason];
  }

  void publish(std::uint32_t channel_id, std::uint64_t receive_time_ns, std::string_view payload) override;
  void stop() override;
  bool listen(std::string& error);
};

// The wss:// context: the spy's certificate and key, and the CA a client's certificate must chain
// to (mutual TLS, as the robot's gRPC servers require). TLS 1.2 at least.
std::shared_ptr<asio::ssl::context> make_tls_context(const FoxgloveServerOptions& o, std::string& error) {
  try {
    auto context = std::make_shared<asio::ssl::context>(asio::ssl::context::tls_server);
    context->set_options(asio::ssl::context::default_workarounds | asio::ssl::context::no_sslv2 |
                         asio::ssl::context::no_sslv3 | asio::ssl::context::no_tlsv1 |
                         asio::ssl::context::no_tlsv1_1 | asio::ssl::context::single_dh_use);
    context->use_certificate_chain_file(o.tls_certificate_file);
    context->use_private_key_file(o.tls_private_key_file, asio::ssl::context::pem);
    context->load_verify_file(o.tls_client_ca_file);
    context->set_verify_mode(asio::ssl::verify_peer | asio::ssl::verify_fail_if_no_peer_cert);
    return context;
  } catch (const std::exception& e) {
    error = "TLS: cannot use " + o.tls_certificate_file + ", " + o.tls_private_key_file + " and " +
            o.tls_client_ca_file + ": " + e.what();
    return nullptr;
  }
}

}  // namespace

FoxgloveServer::FoxgloveServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

template <class Config>
bool ServerImpl<Config>::listen(std::string& error) {
  auto* raw = this;
  Server& s = server;
  s.clear_access_channels(websocketpp::log::alevel::all);
  s.clear_error_channels(websocketpp::log::elevel::all);
  s.set_error_channels(websocketpp::log::elevel::fatal);
  websocketpp::lib::error_code ec;
  s.init_asio(ec);
  if (ec) {
    error = "websocket: " + ec.message();
    return false;
  }
  s.set_reuse_addr(true);
  s.set_validate_handler([raw](Handle h) { return raw->validate(h); });
  s.set_open_handler([raw](Handle h) { raw->on_open(h); });
  s.set_close_handler([raw](Handle h) { raw->on_close(h); });
  s.set_fail_handler([raw](Handle h) { raw->on_fail(h); });
  if constexpr (kTls) {
    s.set_tls_init_handler([raw](Handle) { return raw->tls_context; });
  }
  s.set_message_handler([raw](Handle h, typename Server::message_ptr m) {
    try {
      raw->on_message(h, m);
    } catch (const std::exception& e) {  // never across the server loop
      raw->status(h, 2, std::string("bad request: ") + e.what());
    }
  });
  asio::error_code aec;
  const auto address = asio::ip::make_address(options.host, aec);
  if (aec) {
    error = "not an IP address: " + options.host;
    return false;
  }
  s.listen(asio::ip::tcp::endpoint(address, options.port), ec);
  if (ec) {
    error = "cannot listen on " + options.host + ":" + std::to_string(options.port) + ": " + ec.message();
    return false;
  }
  s.start_accept(ec);
  if (ec) {
    error = "cannot accept: " + ec.message();
    return false;
  }
  bound_port = s.get_local_endpoint(aec).port();
  thread = std::thread([raw] {
    try {
      raw->server.run();
    } catch (const std::exception&) {
      // the loop ends; stop() still joins
    }
  });
  return true;
}

std::unique_ptr<FoxgloveServer> FoxgloveServer::start(const FoxgloveServerOptions& options,
                                                      std::vector<FoxgloveChannel> channels,
                                                      std::string& error) {
  const int tls_files = !options.tls_certificate_file.empty() + !options.tls_private_key_file.empty() +
                        !options.tls_client_ca_file.empty();
  if (tls_files != 0 && tls_files != 3) {
    error = "TLS needs a certificate, its key and the clients' CA (all three)";
    return nullptr;
  }
  auto setup = [&](auto impl) -> std::unique_ptr<FoxgloveServer> {
    impl->options = options;
    impl->channels = std::move(channels);
    for (std::size_t i = 0; i < impl->channels.size(); ++i) impl->channel_index[impl->channels[i].id] = i;
    if (!impl->listen(error)) return nullptr;
    return std::unique_ptr<FoxgloveServer>(new FoxgloveServer(std::move(impl)));
  };
  if (tls_files == 0) return setup(std::make_unique<ServerImpl<websocketpp::config::asio>>());
  auto impl = std::make_unique<ServerImpl<websocketpp::config::asio_tls>>();
  impl->tls_context = make_tls_context(options, error);
  if (!impl->tls_context) return nullptr;
  return setup(std::move(impl));
}

FoxgloveServer::~FoxgloveServer() {
  stop();
}

std::uint16_t FoxgloveServer::port() const {
  return impl_->port();
}

bool FoxgloveServer::tls() const {
  return impl_->tls();
}

void FoxgloveServer::on_first_subscriber(std::function<void(std::uint32_t)> callback) {
  impl_->set_first_subscriber(std::move(callback));
}

void FoxgloveServer::publish(std::uint32_t channel_id, std::uint64_t receive_time_ns,
                             std::string_view payload) {
  impl_->publish(channel_id, receive_time_ns, payload);
}

FoxgloveStats FoxgloveServer::stats() const {
  return impl_->stats();
}

void FoxgloveServer::stop() {
  if (impl_) impl_->stop();
}

template <class Config>
void ServerImpl<Config>::publish(std::uint32_t channel_id, std::uint64_t receive_time_ns,
                                 std::string_view payload) {
  std::lock_guard lock(mutex);
  for (auto& [h, subs] : clients) {
    for (const auto& [sub_id, channel] : subs) {
      if (channel != channel_id) continue;
      websocketpp::lib::error_code ec;
      auto con = server.get_con_from_hdl(h, ec);
      if (ec || !con) continue;
      if (con->get_buffered_amount() > options.max_buffered_bytes) {
        ++counters.frames_dropped;
        continue;
      }
      std::string frame;
      frame.reserve(13 + payload.size());
      frame.push_back('\x01');  // MessageData
      put_le(frame, sub_id, 4);
      put_le(frame, receive_time_ns, 8);
      frame.append(payload);
      con->send(frame, websocketpp::frame::opcode::binary);
      ++counters.frames_sent;
    }
  }
}

template <class Config>
void ServerImpl<Config>::stop() {
  if (stopped.exchange(true)) return;
  websocketpp::lib::error_code ec;
  server.stop_listening(ec);
  {
    std::lock_guard lock(mutex);
    for (auto& [h, subs] : clients)
      server.close(h, websocketpp::close::status::going_away, "server stops", ec);
  }
  server.stop();
  if (thread.joinable()) thread.join();
}

}  // namespace nadine::spy
