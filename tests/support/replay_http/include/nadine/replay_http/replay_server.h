#pragma once
// A replay HTTP server on 127.0.0.1 for offline tests and the demo: it answers recorded exchanges
// (status, headers, body from files) matched on method, host, path and query, replays streams in
// small seeded pieces, records every request it sees (with headers, so tests can check the
// User-Agent) and answers unknown requests with a clear 404 that is also kept as a miss.
//
// Routing to a recorded host: by the Host header, or by a "/_host/<hostname>/" path prefix for
// clients that cannot set Host. A route without a host matches any host.
#include "nadine/common/result.h"

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace nadine::replay {

// How a body is sent in pieces (chunked transfer encoding). Sizes are drawn from a seeded generator.
struct StreamOptions {
  std::size_t piece_min = 1;
  std::size_t piece_max = 24;
  std::uint64_t seed = 1;
  bool crlf = false;               // rewrite "\n" line ends as "\r\n"
  bool keepalive_comments = false; // insert ": ping" SSE comments between events
  bool cut_before_done = false;    // drop everything from "data: [DONE]" on (a truncated stream)
};

struct RecordedResponse {
  int status = 200;
  std::vector<std::pair<std::string, std::string>> headers;  // Content-Type among them
  std::string body;
  std::optional<StreamOptions> stream;  // set: chunked, in pieces
  // true: the handler holds the request until release_held() or stop() (a deterministic timeout).
  bool hold = false;
};

struct Route {
  std::string method = "GET";
  std::string host;  // empty: any host
  std::string path;  // compared with the decoded path and with the path as sent
  std::map<std::string, std::string> query;  // decoded values
  bool query_exact = false;  // false: the route's parameters are a subset of the request's
  RecordedResponse response;
  int times = -1;  // how many requests it answers; -1 unlimited (later routes answer after it is used up)
};

struct RecordedRequest {
  std::string method;
  std::string host;  // from Host (without port) or the /_host/ prefix
  std::string path;      // decoded, without the /_host/ prefix
  std::string raw_path;  // as sent (percent-encoding kept), without the /_host/ prefix
  std::map<std::string, std::string> query;  // decoded, credentials kept out (see canonical_query)
  std::vector<std::pair<std::string, std::string>> headers;
  std::string body;
  bool matched = false;
  int route_index = -1;

  // Case-insensitive header lookup; empty when absent.
  std::string header(const std::string& name) const;
};

// Query parameters that carry credentials: never matched, never recorded.
bool is_credential_parameter(const std::string& name);

// Reads a body file; `.chunks.jsonl` files are framed as SSE ("data: <line>" + blank line, then
// "data: [DONE]"), and `.sse`, `.ndjson` and framed files get default StreamOptions.
Result<RecordedResponse> response_from_file(const std::filesystem::path& file, int status = 200,
                                            std::string content_type = "");

// The content type guessed from a file name (json, xml, txt, sse, ndjson, html).
std::string content_type_for(const std::filesystem::path& file);

// Applies StreamOptions' text variants (crlf, ping comments, cut before [DONE]) to a body.
std::string stream_variant(const std::string& body, const StreamOptions& options);

// Splits a body into seeded random pieces (what the server writes chunk by chunk).
std::vector<std::string> split_pieces(const std::string& body, const StreamOptions& options);

class ReplayServer {
 public:
  // Binds 127.0.0.1 (or `host`) on `port` (0: the OS chooses) and starts serving on its own thread.
  static Result<std::unique_ptr<ReplayServer>> start(const std::string& host = "127.0.0.1",
                                                     int port = 0);
  ~ReplayServer();
  ReplayServer(const ReplayServer&) = delete;
  ReplayServer& operator=(const ReplayServer&) = delete;

  int port() const;
  // "http://127.0.0.1:<port>"
  std::string base_url() const;
  // base_url() + "/_host/<hostname>", for a client config that must reach a given recorded host.
  std::string host_url(const std::string& hostname) const;

  // Routes are tried in the order they were added; the first that matches and is not used up answers.
  void add(Route route);
  // Loads routes from a YAML map (format in the README); body files are relative to `dir`.
  Status load_map(const std::filesystem::path& map_file, const std::filesystem::path& dir);
  void clear_routes();

  std::vector<RecordedRequest> requests() const;
  std::vector<RecordedRequest> misses() const;
  void clear_requests();

  // Lets every held request finish (with its recorded response).
  void release_held();
  void stop();

 private:
  struct Impl;
  explicit ReplayServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace nadine::replay
