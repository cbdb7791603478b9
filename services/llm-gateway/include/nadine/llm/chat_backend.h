#pragma once
// The port every LLM backend implements: one streaming chat call and embeddings.
#include <mutex>
#include <string>

#include "nadine/common/result.h"
#include "nadine/llm/chat_types.h"

namespace nadine::llm {

// Per-backend figures, for logs, the CLI and the benchmark.
struct BackendStatsSnapshot {
  std::int64_t calls = 0;
  std::int64_t errors = 0;
  std::int64_t retries = 0;
  std::int64_t cancelled = 0;
  std::int64_t fallbacks = 0;  // calls answered by the fallback backend instead
  std::int64_t prompt_tokens = 0;
  std::int64_t completion_tokens = 0;
  std::int64_t first_tokens = 0;  // calls that produced a first token
  Nanos first_token_total = 0;
  Nanos first_token_max = 0;
  Nanos first_token_last = -1;
  double mean_first_token_ms() const {
    return first_tokens == 0 ? 0.0 : to_millis(first_token_total) / static_cast<double>(first_tokens);
  }
};

class BackendStats {
 public:
  void record_call(const Result<ChatResult>& result, int retries);
  void record_fallback();
  BackendStatsSnapshot snapshot() const;

 private:
  mutable std::mutex mutex_;
  BackendStatsSnapshot data_;
};

class ChatBackend {
 public:
  virtual ~ChatBackend() = default;

  // Runs one chat call. `on_chunk` receives text deltas as they arrive and assembled tool calls;
  // it runs on the calling thread. Returns the whole answer, or kCancelled when `cancel` fired,
  // kTimeout, kUnavailable, kRejected (4xx, quota), kMalformed (unparseable answer).
  virtual Result<ChatResult> chat(const ChatRequest& request, const ChunkCallback& on_chunk,
                                  const CancelToken& cancel) = 0;
  virtual Result<EmbedResult> embed(const EmbedRequest& request) = 0;

  virtual std::string name() const = 0;           // "openai" | "reflex"
  virtual std::string default_model() const = 0;
  // False while the backend knows it cannot answer (e.g. after insufficient_quota).
  virtual bool available() const { return true; }
  virtual BackendStatsSnapshot stats() const = 0;
};

}  // namespace nadine::llm
