#pragma once
// The shared way every tool reaches its APIs: per-backend token buckets and single-flight, a
// response cache keyed by the canonical request, 429 back-off, and transport errors turned into
// tool error codes. Time comes from the injected clock.
#include "nadine/common/clock.h"
#include "nadine/tool_hub/http_client.h"
#include "nadine/tool_hub/rate_limiter.h"
#include "nadine/tool_hub/tool.h"
#include "nadine/tool_hub/ttl_cache.h"

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace nadine::tools {

struct Backend {
  std::string id;            // "open-meteo", "gdelt", ...
  RatePolicy rate;
  Nanos cache_ttl = 0;
  Nanos backoff_after_429 = 60 * kNanosPerSecond;  // when the 429 has no Retry-After
  bool serial = false;       // one request at a time (Open-Meteo's terms, the Action API's etiquette)
};

struct Fetched {
  bool ok = false;
  ToolError error = ToolError::kNone;  // set when !ok
  std::string detail;                  // why, for logs (never shown to the LLM unsanitised)
  HttpResponse response;               // set when ok (any status but 429 and 5xx)
  bool cached = false;
};

class Upstream {
 public:
  Upstream(HttpClient& http, const Clock& clock, std::size_t cache_entries = 256);

  void add_backend(Backend backend);
  // GET `url` for `backend` within `timeout_ms`: cache, rate limit, fetch. 2xx answers are cached.
  // 429 becomes rate_limited (and closes the backend for Retry-After or its back-off); 5xx
  // upstream_error; timeouts unavailable; connection failures offline.
  Fetched get(const std::string& backend, const std::string& url, long timeout_ms,
              std::vector<std::pair<std::string, std::string>> headers = {});
  void block(const std::string& backend, Nanos duration) { limiters_.block_for(backend, duration); }

  const Clock& clock() const { return clock_; }
  HttpClient& http() { return http_; }

 private:
  HttpClient& http_;
  const Clock& clock_;
  RateLimiters limiters_;
  TtlCache<HttpResponse> cache_;
  std::mutex mutex_;
  std::map<std::string, Backend> backends_;
  std::map<std::string, std::unique_ptr<std::mutex>> serial_;
};

}  // namespace nadine::tools
