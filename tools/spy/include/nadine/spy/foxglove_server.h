#pragma once
// The Foxglove WebSocket protocol (foxglove.websocket.v1) server side, on websocketpp: a client
// is told the server's info and every channel (advertise, with its schema), subscribes and
// unsubscribes by channel id, and gets binary message frames (opcode 1, subscription id, receive
// time, payload). Client publishing, parameters and services are not offered. With TLS files it
// serves wss:// (mutual TLS: the client must show a certificate of the given CA), else ws://.
// C++17 on purpose: websocketpp 0.8 does not compile as C++20, so this header and its source
// carry no project headers and build in their own target (nadine_spy_foxglove_server).
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace nadine::spy {

struct FoxgloveChannel {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding;         // "cdr" | "json"
  std::string schema_name;      // "nadine::Utterance"
  std::string schema_encoding;  // "omgidl" | "jsonschema"
  std::string schema;           // text
};

struct FoxgloveServerOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 8765;  // 0: chosen by the OS (see port())
  std::string name = "nadine spy";
  std::size_t max_buffered_bytes = 16 << 20;  // a slower client loses frames beyond this, not the robot
  // All three set: wss:// with this certificate chain and key (PEM), and only clients whose
  // certificate `tls_client_ca_file` signed are let in. All empty: plaintext ws://.
  std::string tls_certificate_file;
  std::string tls_private_key_file;
  std::string tls_client_ca_file;
};

struct FoxgloveStats {
  std::uint64_t clients = 0, frames_sent = 0, frames_dropped = 0;
  std::uint64_t refused = 0;  // connections that failed before opening (TLS handshake, subprotocol)
  std::map<std::string, std::uint64_t> refusal_reasons;  // why, as the library says it
};

class FoxgloveServer {
 public:
  // Listens and serves on its own thread; nullptr and `error` filled when it cannot listen.
  static std::unique_ptr<FoxgloveServer> start(const FoxgloveServerOptions& options,
                                               std::vector<FoxgloveChannel> channels, std::string& error);
  ~FoxgloveServer();
  std::uint16_t port() const;
  bool tls() const;
  // Called (from the server thread) when a channel gets its first subscriber since start.
  void on_first_subscriber(std::function<void(std::uint32_t channel_id)> callback);
  // Sends one message to every subscription of the channel. Thread safe.
  void publish(std::uint32_t channel_id, std::uint64_t receive_time_ns, std::string_view payload);
  FoxgloveStats stats() const;
  void stop();

  struct Impl;  // ws:// or wss:// (websocketpp's two configurations), behind one interface

 private:
  explicit FoxgloveServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace nadine::spy
