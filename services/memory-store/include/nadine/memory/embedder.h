#pragma once
// Embedders behind one interface (specs/memory.md section 6). Every vector is L2-normalised, so
// inner product is cosine. id() names the model and its parameters: an index records the id of the
// embedder that filled it and is never searched with another one.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "nadine/common/result.h"
#include "nadine/http/retry.h"
#include "nadine/http/transport.h"

namespace nadine::memory {

using Vector = std::vector<float>;

class Embedder {
 public:
  virtual ~Embedder() = default;
  virtual const std::string& id() const = 0;
  virtual int dim() const = 0;
  // One vector per text, in order. Thread safe.
  virtual Result<std::vector<Vector>> embed(const std::vector<std::string>& texts) const = 0;
};

// Offline, deterministic: word uni/bi-grams and character n-grams, (1 + ln tf) x idf, signed feature
// hashing into 2^bucket_bits buckets, sparse random projection to `dim`, L2 normalisation.
struct HashedEmbedderOptions {
  // Defaults tuned on the LoCoMo dev split (conversations 0-4) only; see README "Tuning".
  int dim = 512;
  int bucket_bits = 18;
  std::uint64_t seed = 0x6e6164696e65ULL;  // "nadine"
  double unigram_weight = 1.0;
  double bigram_weight = 0.0;
  double chargram_weight = 0.8;
  int chargram_min = 3;
  int chargram_max = 5;
};
std::unique_ptr<Embedder> make_hashed_embedder(const HashedEmbedderOptions& options = {});

// OpenAI-compatible POST {base_url}/v1/embeddings (OpenAI, Ollama, llama.cpp, vLLM).
struct OpenAiEmbedderOptions {
  std::string base_url = "https://api.openai.com";  // NADINE_EMBED_URL overrides
  std::string model = "text-embedding-3-small";
  int dim = 1536;                // expected; a response of another size is an error
  bool send_dimensions = false;  // send "dimensions": dim (models that support shortening)
  int batch_size = 64;
  int max_attempts = 3;          // retries on transport errors, 429 and 5xx
  int timeout_ms = 30000;        // per attempt
  int retry_backoff_ms = 500;    // the first wait; doubled per retry up to 8 s, with jitter. A
                                 // server's Retry-After / retry-after-ms wins when it says more.
  std::string api_key;           // empty: OPENAI_API_KEY from the environment; never logged
  // libs/http: the transport (null: the curl one), the waits between attempts (null: real
  // sleeping; tests move a ManualClock) and the seed of their jitter.
  std::shared_ptr<http::Transport> transport;
  http::Sleeper* sleeper = nullptr;
  std::uint64_t jitter_seed = 0x656d626564ULL;
};
Result<std::unique_ptr<Embedder>> make_openai_embedder(OpenAiEmbedderOptions options);

// Parses a /v1/embeddings response body: sorted by index, each vector checked against `dim`
// (dim <= 0: taken from the first vector), normalised.
Result<std::vector<Vector>> parse_embeddings_response(const std::string& body, int dim, std::size_t expected_count);

void l2_normalise(Vector& v);

}  // namespace nadine::memory
