#include <algorithm>

#include "nadine/llm/chat_backend.h"

namespace nadine::llm {

void BackendStats::record_call(const Result<ChatResult>& result, int retries) {
  std::lock_guard lock(mutex_);
  ++data_.calls;
  data_.retries += retries;
  if (!result.ok()) {
    if (result.error().code == ErrorCode::kCancelled) ++data_.cancelled;
    else ++data_.errors;
    return;
  }
  const ChatResult& r = result.value();
  data_.prompt_tokens += r.usage.prompt_tokens;
  data_.completion_tokens += r.usage.completion_tokens;
  if (r.time_to_first_token >= 0) {
    ++data_.first_tokens;
    data_.first_token_total += r.time_to_first_token;
    data_.first_token_max = std::max(data_.first_token_max, r.time_to_first_token);
    data_.first_token_last = r.time_to_first_token;
  }
}

void BackendStats::record_fallback() {
  std::lock_guard lock(mutex_);
  ++data_.fallbacks;
}

BackendStatsSnapshot BackendStats::snapshot() const {
  std::lock_guard lock(mutex_);
  return data_;
}

}  // namespace nadine::llm
