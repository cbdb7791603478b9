#pragma once
// When to retry a failed call and how long to wait (agent-llm.md §6, after openai-python's
// _base_client.py: 2 retries, 0.5 s initial delay, 8 s cap, x-should-retry and Retry-After obeyed).
#include <map>
#include <optional>
#include <string>

#include "nadine/common/clock.h"
#include "nadine/common/result.h"
#include "nadine/llm/chat_types.h"
#include "nadine/llm/openai_wire.h"

namespace nadine::llm {

using HeaderMap = std::map<std::string, std::string>;  // names lower-cased

struct RetryPolicy {
  int max_retries = 2;
  Nanos initial_delay = millis(500);
  Nanos max_delay = millis(8000);
};

struct FailureClass {
  bool retryable = false;
  bool backend_unusable = false;  // insufficient quota, bad key: stop sending to this backend for a while
  bool configuration_error = false;  // 401/403/404: worth one loud log line
  ErrorCode code = ErrorCode::kUnavailable;
};

// An HTTP answer that was not 2xx.
FailureClass classify_http_failure(int status, const ApiError& error, const HeaderMap& headers);

// retry-after-ms, else retry-after (seconds or an HTTP date, relative to `wall_now_seconds`).
// Only positive delays count.
std::optional<Nanos> advised_retry_delay(const HeaderMap& headers, std::int64_t wall_now_seconds);
// OpenAI's 429 message says "Please try again in 26.604s." or "in 6ms."; used when no header does.
std::optional<Nanos> retry_hint_from_message(const std::string& message);
// min(initial·2^n, max) × (1 − 0.25·jitter), jitter in [0, 1).
Nanos backoff_delay(int retry_number, const RetryPolicy& policy, double jitter);

// Waits between attempts. Tests inject one that records the delay and advances a ManualClock.
class Sleeper {
 public:
  virtual ~Sleeper() = default;
  // False when `cancel` fired during the wait.
  virtual bool sleep_for(Nanos duration, const CancelToken& cancel) = 0;
};

class RealSleeper final : public Sleeper {
 public:
  bool sleep_for(Nanos duration, const CancelToken& cancel) override;
  static RealSleeper& instance();
};

}  // namespace nadine::llm
