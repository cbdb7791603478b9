// OpenAI-compatible /v1/embeddings over libs/http: batched, retried with the project's back-off
// (and the server's Retry-After), the key never logged. Waiting goes through an http::Sleeper, so
// tests never sleep.
#include <algorithm>
#include <cstdlib>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>

#include "nadine/common/clock.h"
#include "nadine/common/log.h"
#include "nadine/memory/embedder.h"

namespace nadine::memory {
namespace {

// What a failed attempt leaves: the error, whether another attempt may succeed, and how long the
// server asked us to wait.
struct Failure {
  Error error;
  bool retryable = false;
  std::optional<Nanos> advised_delay;
};

class OpenAiEmbedder final : public Embedder {
 public:
  explicit OpenAiEmbedder(OpenAiEmbedderOptions options)
      : options_(std::move(options)), jitter_(options_.jitter_seed) {
    while (!options_.base_url.empty() && options_.base_url.back() == '/') options_.base_url.pop_back();
    id_ = "openai-compat;url=" + options_.base_url + ";model=" + options_.model + ";dim=" + std::to_string(options_.dim);
    sleeper_ = options_.sleeper != nullptr ? options_.sleeper : &http::RealSleeper::instance();
    transport_ = options_.transport ? options_.transport : http::make_curl_transport();
  }

  const std::string& id() const override { return id_; }
  int dim() const override { return options_.dim; }

  Result<std::vector<Vector>> embed(const std::vector<std::string>& texts) const override {
    std::vector<Vector> out;
    out.reserve(texts.size());
    for (std::size_t start = 0; start < texts.size(); start += options_.batch_size) {
      const std::size_t end = std::min(texts.size(), start + static_cast<std::size_t>(options_.batch_size));
      nlohmann::json request = {{"model", options_.model}, {"encoding_format", "float"}};
      auto& input = request["input"] = nlohmann::json::array();
      // The API refuses empty strings.
      for (std::size_t i = start; i < end; ++i) input.push_back(texts[i].empty() ? std::string(" ") : texts[i]);
      if (options_.send_dimensions) request["dimensions"] = options_.dim;
      auto body = post_with_retries(request.dump());
      if (!body) return body.error();
      auto vectors = parse_embeddings_response(*body, options_.dim, end - start);
      if (!vectors) return vectors.error();
      for (auto& v : *vectors) out.push_back(std::move(v));
    }
    return out;
  }

 private:
  Result<std::string> post_with_retries(const std::string& body) const {
    http::RetryPolicy policy;
    policy.max_retries = options_.max_attempts - 1;
    policy.initial_delay = millis(options_.retry_backoff_ms);
    const CancelToken never;
    for (int retries = 0;; ++retries) {
      std::string reply;
      Failure failure;
      if (post(body, reply, failure)) return reply;
      if (!failure.retryable || retries >= policy.max_retries) return failure.error;
      const Nanos backoff = http::backoff_delay(retries, policy, next_jitter());
      const Nanos delay = failure.advised_delay ? std::max(*failure.advised_delay, backoff) : backoff;
      log::warn("embeddings request failed (attempt {}/{}), again in {:.0f} ms: {}", retries + 1, options_.max_attempts,
                to_millis(delay), failure.error.message);
      if (!sleeper_->sleep_for(delay, never)) return failure.error;
    }
  }

  // One attempt: true with the body of a 200, else false with what went wrong.
  bool post(const std::string& body, std::string& reply, Failure& failure) const {
    http::Request request;
    request.method = "POST";
    request.url = options_.base_url + "/v1/embeddings";
    request.headers.emplace_back("Content-Type", "application/json");
    if (!options_.api_key.empty()) request.headers.emplace_back("Authorization", "Bearer " + options_.api_key);
    request.body = body;
    request.total_timeout = millis(options_.timeout_ms);
    request.connect_timeout = std::min(request.total_timeout, millis(2000));
    auto response = transport_->send(request);
    if (!response) {
      const ErrorCode code = response.error().code;
      failure.error = make_error(code, "embeddings request to " + request.url + " failed: " + response.error().message);
      failure.retryable = code == ErrorCode::kUnavailable || code == ErrorCode::kTimeout;
      return false;
    }
    if (response->status == 200) {
      reply = std::move(response->body);
      return true;
    }
    std::string message = response->body.substr(0, 300);
    const auto j = nlohmann::json::parse(response->body, nullptr, false);
    if (j.is_object() && j.contains("error") && j["error"].is_object() && j["error"].contains("message") &&
        j["error"]["message"].is_string())
      message = j["error"]["message"].get<std::string>();
    failure.retryable = response->status == 429 || response->status >= 500;
    failure.error = make_error(failure.retryable ? ErrorCode::kUnavailable : ErrorCode::kRejected,
                               "embeddings HTTP " + std::to_string(response->status) + ": " + message);
    failure.advised_delay = http::advised_retry_delay(response->headers, wall_clock_now() / kNanosPerSecond);
    return false;
  }

  double next_jitter() const {
    std::lock_guard lock(jitter_mutex_);
    return std::uniform_real_distribution<double>(0.0, 1.0)(jitter_);
  }

  OpenAiEmbedderOptions options_;
  std::string id_;
  std::shared_ptr<http::Transport> transport_;
  http::Sleeper* sleeper_ = nullptr;
  mutable std::mutex jitter_mutex_;
  mutable std::mt19937_64 jitter_;
};

}  // namespace

Result<std::vector<Vector>> parse_embeddings_response(const std::string& body, int dim, std::size_t expected_count) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(body);
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kMalformed, std::string("embeddings response is not JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("data") || !j["data"].is_array())
    return make_error(ErrorCode::kMalformed, "embeddings response has no data array");
  std::vector<std::pair<long long, Vector>> indexed;
  for (const auto& item : j["data"]) {
    if (!item.is_object() || !item.contains("embedding") || !item["embedding"].is_array())
      return make_error(ErrorCode::kMalformed, "embeddings response item without an embedding array");
    const long long index = item.contains("index") && item["index"].is_number_integer()
                                ? item["index"].get<long long>()
                                : static_cast<long long>(indexed.size());
    Vector v;
    v.reserve(item["embedding"].size());
    for (const auto& x : item["embedding"]) {
      if (!x.is_number()) return make_error(ErrorCode::kMalformed, "embedding holds a non-number");
      v.push_back(x.get<float>());
    }
    if (dim <= 0) dim = static_cast<int>(v.size());
    if (static_cast<int>(v.size()) != dim)
      return make_error(ErrorCode::kMalformed, "embedding of dimension " + std::to_string(v.size()) + ", expected " +
                                                   std::to_string(dim));
    l2_normalise(v);
    indexed.emplace_back(index, std::move(v));
  }
  std::sort(indexed.begin(), indexed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  if (indexed.size() != expected_count)
    return make_error(ErrorCode::kMalformed, "embeddings response has " + std::to_string(indexed.size()) +
                                                 " vectors for " + std::to_string(expected_count) + " inputs");
  for (std::size_t i = 0; i < indexed.size(); ++i) {
    if (indexed[i].first != static_cast<long long>(i))
      return make_error(ErrorCode::kMalformed, "embeddings response indices are not 0.." + std::to_string(expected_count - 1));
  }
  std::vector<Vector> out;
  out.reserve(indexed.size());
  for (auto& [index, v] : indexed) out.push_back(std::move(v));
  return out;
}

Result<std::unique_ptr<Embedder>> make_openai_embedder(OpenAiEmbedderOptions options) {
  if (const char* url = std::getenv("NADINE_EMBED_URL"); url && *url) options.base_url = url;
  if (options.api_key.empty()) {
    if (const char* key = std::getenv("OPENAI_API_KEY"); key && *key) options.api_key = key;
  }
  if (options.base_url.empty()) return make_error(ErrorCode::kInvalidArgument, "embedder base_url is empty");
  if (options.dim <= 0) return make_error(ErrorCode::kInvalidArgument, "embedder dim must be positive");
  if (options.batch_size <= 0 || options.batch_size > 2048)
    return make_error(ErrorCode::kInvalidArgument, "embedder batch_size must be in [1, 2048]");
  if (options.max_attempts < 1) options.max_attempts = 1;
  log::register_secret(options.api_key);
  return std::unique_ptr<Embedder>(std::make_unique<OpenAiEmbedder>(std::move(options)));
}

}  // namespace nadine::memory
