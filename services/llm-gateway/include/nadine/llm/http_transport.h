#pragma once
// The HTTP port of the OpenAI backend: one POST with a streamed body. The real implementation is
// libcurl (curl_transport.cpp); it aborts the transfer as soon as the cancel token fires.
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "nadine/common/result.h"
#include "nadine/llm/chat_types.h"
#include "nadine/llm/retry_policy.h"

namespace nadine::llm {

struct HttpRequest {
  std::string url;
  std::vector<std::string> headers;  // "Name: value"
  std::string body;
  Nanos connect_timeout = millis(2000);
  Nanos first_byte_timeout = millis(10000);  // until the first body byte (the first token's bound)
  Nanos idle_timeout = millis(30000);        // longest silence between body bytes
  Nanos total_timeout = millis(120000);
};

struct HttpResponse {
  int status = 0;
  HeaderMap headers;
  std::string error_body;  // the body of a non-2xx answer (capped); 2xx bodies go to the callback
};

// Receives 2xx body bytes as they arrive; returning false aborts the transfer.
using BodyCallback = std::function<bool(const HttpResponse& head, std::string_view bytes)>;

class HttpTransport {
 public:
  virtual ~HttpTransport() = default;
  // kUnavailable: could not connect or the connection broke; kTimeout: a deadline passed;
  // kCancelled: the token fired or the callback asked to stop. An HTTP error status is not an
  // error here: it comes back in HttpResponse.
  virtual Result<HttpResponse> post(const HttpRequest& request, const BodyCallback& on_body,
                                    const CancelToken& cancel) = 0;
};

// libcurl, with a small pool of handles so connections to the server are reused.
std::shared_ptr<HttpTransport> make_curl_transport();

}  // namespace nadine::llm
