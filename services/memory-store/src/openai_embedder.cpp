// OpenAI-compatible /v1/embeddings over libcurl: batched, retried, the key never logged.
#include <curl/curl.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <thread>

#include "nadine/common/log.h"
#include "nadine/memory/embedder.h"

namespace nadine::memory {
namespace {

std::size_t write_body(char* data, std::size_t size, std::size_t count, void* user) {
  static_cast<std::string*>(user)->append(data, size * count);
  return size * count;
}

struct HttpReply {
  long status = 0;
  std::string body;
};

class OpenAiEmbedder final : public Embedder {
 public:
  explicit OpenAiEmbedder(OpenAiEmbedderOptions options) : options_(std::move(options)) {
    while (!options_.base_url.empty() && options_.base_url.back() == '/') options_.base_url.pop_back();
    id_ = "openai-compat;url=" + options_.base_url + ";model=" + options_.model + ";dim=" + std::to_string(options_.dim);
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
      auto batch = post_with_retries(request.dump());
      if (!batch) return batch.error();
      auto vectors = parse_embeddings_response(batch->body, options_.dim, end - start);
      if (!vectors) return vectors.error();
      for (auto& v : *vectors) out.push_back(std::move(v));
    }
    return out;
  }

 private:
  Result<HttpReply> post_with_retries(const std::string& body) const {
    Error last{ErrorCode::kUnavailable, "no attempt made"};
    for (int attempt = 1; attempt <= options_.max_attempts; ++attempt) {
      auto reply = post(body);
      if (reply && reply->status == 200) return reply;
      if (reply) {
        std::string message = reply->body.substr(0, 300);
        try {
          auto j = nlohmann::json::parse(reply->body);
          if (j.contains("error") && j["error"].is_object() && j["error"].contains("message"))
            message = j["error"]["message"].get<std::string>();
        } catch (const std::exception&) {
        }
        const bool retryable = reply->status == 429 || reply->status >= 500;
        last = make_error(reply->status == 429 || reply->status >= 500 ? ErrorCode::kUnavailable : ErrorCode::kRejected,
                          "embeddings HTTP " + std::to_string(reply->status) + ": " + message);
        if (!retryable) return last;
      } else {
        last = reply.error();
      }
      if (attempt < options_.max_attempts) {
        log::warn("embeddings request failed (attempt {}/{}): {}", attempt, options_.max_attempts, last.message);
        std::this_thread::sleep_for(std::chrono::milliseconds(options_.retry_backoff_ms * attempt));
      }
    }
    return last;
  }

  Result<HttpReply> post(const std::string& body) const {
    CURL* curl = curl_easy_init();
    if (!curl) return make_error(ErrorCode::kInternal, "curl_easy_init failed");
    HttpReply reply;
    const std::string url = options_.base_url + "/v1/embeddings";
    curl_slist* headers = curl_slist_append(nullptr, "Content-Type: application/json");
    if (!options_.api_key.empty()) {
      const std::string auth = "Authorization: Bearer " + options_.api_key;
      headers = curl_slist_append(headers, auth.c_str());
    }
    curl_easy_setopt(curl, CURLOPT_URL, url.c_str());
    curl_easy_setopt(curl, CURLOPT_HTTPHEADER, headers);
    curl_easy_setopt(curl, CURLOPT_POSTFIELDS, body.c_str());
    curl_easy_setopt(curl, CURLOPT_POSTFIELDSIZE, static_cast<long>(body.size()));
    curl_easy_setopt(curl, CURLOPT_WRITEFUNCTION, write_body);
    curl_easy_setopt(curl, CURLOPT_WRITEDATA, &reply.body);
    curl_easy_setopt(curl, CURLOPT_TIMEOUT_MS, static_cast<long>(options_.timeout_ms));
    curl_easy_setopt(curl, CURLOPT_NOSIGNAL, 1L);
    const CURLcode rc = curl_easy_perform(curl);
    curl_easy_getinfo(curl, CURLINFO_RESPONSE_CODE, &reply.status);
    curl_slist_free_all(headers);
    curl_easy_cleanup(curl);
    if (rc != CURLE_OK) {
      return make_error(rc == CURLE_OPERATION_TIMEDOUT ? ErrorCode::kTimeout : ErrorCode::kUnavailable,
                        std::string("embeddings request to ") + url + " failed: " + curl_easy_strerror(rc));
    }
    return reply;
  }

  OpenAiEmbedderOptions options_;
  std::string id_;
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
  static const bool curl_ready = curl_global_init(CURL_GLOBAL_DEFAULT) == CURLE_OK;
  if (!curl_ready) return make_error(ErrorCode::kInternal, "curl_global_init failed");
  return std::unique_ptr<Embedder>(std::make_unique<OpenAiEmbedder>(std::move(options)));
}

}  // namespace nadine::memory
