#pragma once
// The HTTP port of the tool hub: tools talk to an HttpClient, the service passes the libcurl one,
// unit tests may pass a fake. Failures of the network are Results, never exceptions.
#include "nadine/common/result.h"

#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace nadine::tools {

struct HttpRequest {
  std::string method = "GET";
  std::string url;
  std::vector<std::pair<std::string, std::string>> headers;
  std::string body;
  long timeout_ms = 4000;  // total for this request, connect included
};

struct HttpResponse {
  long status = 0;
  std::map<std::string, std::string> headers;  // names lower case; the last response's headers
  std::string body;                            // decoded (gzip undone)
  std::string effective_url;                   // after redirects

  std::string header(const std::string& lower_name) const {
    auto it = headers.find(lower_name);
    return it == headers.end() ? std::string() : it->second;
  }
};

// Error codes an HttpClient returns:
//   kTimeout      connect or total timeout
//   kUnavailable  cannot resolve or connect, TLS failure, connection reset
//   kRejected     too many redirects, or a redirect to a protocol that is not allowed
//   kMalformed    body over the cap, broken encoding
class HttpClient {
 public:
  virtual ~HttpClient() = default;
  virtual Result<HttpResponse> fetch(const HttpRequest& request) = 0;
  virtual std::string user_agent() const = 0;
};

struct CurlClientOptions {
  std::string product_version = "0.1.0";
  std::string contact = "https://github.com/nadine-robot/nadine; nadine-robot@example.org";
  long connect_timeout_ms = 2000;
  long max_redirects = 3;
  std::size_t max_body_bytes = 2 * 1024 * 1024;
};

// "NadineToolService/<version> (<contact>) libcurl/<version>"
std::string make_user_agent(const CurlClientOptions& options);

// A libcurl client: gzip, a connect timeout, at most N redirects (https only when the request was
// https; http stays allowed for loopback and LAN backends such as a private SearXNG), a body cap.
std::unique_ptr<HttpClient> make_curl_client(const CurlClientOptions& options);

// Percent-encodes everything except unreserved characters (RFC 3986), so "/" "?" "#" "%" are safe
// inside one path segment or one query value.
std::string url_encode(const std::string& text);
// "https://a.b:8080/x" -> "a.b"
std::string url_host(const std::string& url);

}  // namespace nadine::tools
