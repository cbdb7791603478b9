// The offline default embedder. Deterministic by construction: fixed hashes, a fixed background
// corpus for the IDF table, accumulation in double in a fixed order.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <algorithm>
#include <map>
#include <unordered_map>
#include <unordered_set>

#include "nadine/memory/embedder.h"
#include "nadine/memory/sha256.h"
#include "nadine/memory/text_tokenizer.h"
#include "nadine/memory/utf8.h"
#include "nadine/text/hash.h"

namespace nadine::memory {
namespace {

// Everyday English, one "document" per line, so that the IDF table knows which words and
// character n-grams are common. It is part of the embedder's identity (its digest is in the id).
constexpr const char* kBackgroundCorpus = R"(I think it is a good idea to go there with you and the kids this weekend.
How was your day? It was fine, thank you, I had a lot of work to do but it went well.
We went to the park on Saturday and the weather was really nice, so we stayed until the evening.
She told me that she would call me back later, but I have not heard from her yet.
Do you want to have dinner with us tonight? We are going to make pasta and a salad.
That sounds great! I love that, it makes me so happy to hear that things are going well for you.
What are you doing these days? I have been busy with my job and my family, as usual.
He said that the meeting was moved to next Monday because the manager was not available.
It has been a long time since we last talked. What have you been up to lately?
I am so proud of you for doing this, it must have been hard but you did it.
They were looking for a new house near the school, with a garden for the dog.
Thanks for asking, I am doing well. I just came back from a trip with my friends.
Can you tell me more about it? I would like to know what happened and how you feel about it.
Yes, I remember that day very well, it was one of the best days of my life.
We should meet again soon, maybe next week, if you have some time.
The book I am reading is about a family who moves to a small town by the sea.
My mother used to cook for all of us every Sunday, and we would sit together for hours.
I really enjoy spending time outside, walking, running, or just sitting in the sun.
Oh no, I am sorry to hear that. Is there anything I can do to help you?
This is the first time I have tried something like this, and I was a bit nervous.
It is important to take care of yourself and to find time to relax and rest.
Last year we went to the mountains for a few days, and it was very cold at night.
What do you think about the new place? I think it looks nice, but it is a little expensive.
I have always wanted to learn how to play an instrument, maybe the guitar or the piano.
Good morning! Did you sleep well? I slept for almost nine hours, which is rare for me.
There was a lot of traffic on the way home, so I was late for the appointment.
The children were playing in the garden while we were talking in the kitchen.
I am not sure if I can come, but I will let you know as soon as possible.
Wow, that is amazing! You must be so excited about it. When does it start?
We talked about our plans for the future and what we want to do next year.
She has been working at the hospital for five years and she really likes her colleagues.
I found an old photo of us from when we were young, it made me smile.
Let me know if you need anything, I am always here for you.
It was a really fun experience and I learned a lot from the people I met there.
My friend gave me a present for my birthday, a beautiful painting of a lake.
The food at that restaurant was delicious, we should go there again together.
Sometimes it is hard to find the right words to say what you really feel.
He was very tired after work, so he went to bed early and did not watch the game.
We have been friends for many years and we still talk to each other every week.
I started a new hobby last month and I have been practicing every day since then.
Hello, nice to meet you. My name is Nadine, and I am happy to talk with you today.
Could you please repeat that? I did not quite understand what you meant.
The city was full of people because of the festival, with music and food everywhere.
I hope you have a wonderful day, and take care of yourself.
They decided to adopt a cat from the shelter, and now it sleeps on their bed.
It was raining all day, so we stayed at home, watched a movie and played games.
I want to thank you for your support, it really means a lot to me.
What time is it now? It is almost six o'clock in the evening.
Our teacher asked us to write a story about something that changed our lives.
After the concert we went for a walk along the river and talked until midnight.)";

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// libs/text's 64-bit FNV-1a: the same constants as always, so the id and every vector stay the same.
using text::fnv1a64;

enum class FeatureType : char { kUnigram = 'w', kBigram = 'b', kChargram = 'c' };

struct Feature {
  std::uint64_t hash;
  FeatureType type;
};

class HashedEmbedder final : public Embedder {
 public:
  explicit HashedEmbedder(const HashedEmbedderOptions& options) : options_(options) {
    mask_ = (std::uint64_t{1} << options_.bucket_bits) - 1;
    fit_idf();
    char seed_hex[32];
    std::snprintf(seed_hex, sizeof seed_hex, "%llx", static_cast<unsigned long long>(options_.seed));
    char weights[96];
    std::snprintf(weights, sizeof weights, "%g,%g,%g", options_.unigram_weight, options_.bigram_weight,
                  options_.chargram_weight);
    id_ = "hash-tfidf-v1;d=" + std::to_string(options_.dim) + ";buckets=" + std::to_string(options_.bucket_bits) +
          ";ngrams=w1,w2,c" + std::to_string(options_.chargram_min) + "-" + std::to_string(options_.chargram_max) +
          ";w=" + weights + ";seed=" + seed_hex + ";idf=" + idf_digest_.substr(0, 12);
  }

  const std::string& id() const override { return id_; }
  int dim() const override { return options_.dim; }

  Result<std::vector<Vector>> embed(const std::vector<std::string>& texts) const override {
    std::vector<Vector> out;
    out.reserve(texts.size());
    for (const auto& text : texts) out.push_back(embed_one(text));
    return out;
  }

 private:
  std::uint64_t feature_hash(FeatureType type, std::string_view a, std::string_view b = {}) const {
    std::uint64_t h = fnv1a64(std::string_view(reinterpret_cast<const char*>(&type), 1));
    h = fnv1a64(a, h);
    if (!b.empty()) {
      h = fnv1a64(std::string_view("\x1f", 1), h);
      h = fnv1a64(b, h);
    }
    return splitmix64(h ^ options_.seed);
  }

  void features(std::string_view text, std::vector<Feature>& out) const {
    const std::vector<std::string> words = tokenize_words(text);
    std::vector<const std::string*> content;
    for (const auto& w : words) {
      if (!is_stop_word(w)) content.push_back(&w);
    }
    for (const auto* w : content) out.push_back({feature_hash(FeatureType::kUnigram, *w), FeatureType::kUnigram});
    for (std::size_t i = 1; i < content.size(); ++i)
      out.push_back({feature_hash(FeatureType::kBigram, *content[i - 1], *content[i]), FeatureType::kBigram});
    for (const auto* w : content) {
      auto decoded = decode_utf8("<" + *w + ">");
      if (!decoded) continue;
      const std::u32string& padded = *decoded;
      for (int n = options_.chargram_min; n <= options_.chargram_max; ++n) {
        if (static_cast<int>(padded.size()) < n) break;
        for (std::size_t s = 0; s + n <= padded.size(); ++s) {
          const std::string gram = encode_utf8(std::u32string_view(padded).substr(s, n));
          out.push_back({feature_hash(FeatureType::kChargram, gram), FeatureType::kChargram});
        }
      }
    }
  }

  void fit_idf() {
    std::vector<std::string> docs;
    std::string_view corpus(kBackgroundCorpus);
    std::size_t start = 0;
    while (start < corpus.size()) {
      std::size_t end = corpus.find('\n', start);
      if (end == std::string_view::npos) end = corpus.size();
      docs.emplace_back(corpus.substr(start, end - start));
      start = end + 1;
    }
    const double n_docs = static_cast<double>(docs.size());
    std::unordered_map<std::uint64_t, int> df;
    std::vector<Feature> feats;
    for (const auto& doc : docs) {
      feats.clear();
      features(doc, feats);
      std::unordered_set<std::uint64_t> seen;
      for (const auto& f : feats) seen.insert(f.hash & mask_);
      for (auto b : seen) ++df[b];
    }
    max_idf_ = std::log(1.0 + (n_docs + 0.5) / 0.5);
    // Sorted, so the digest does not depend on hash-map iteration order.
    std::map<std::uint64_t, double> sorted;
    for (const auto& [bucket, count] : df)
      sorted[bucket] = std::log(1.0 + (n_docs - count + 0.5) / (count + 0.5));
    Sha256 digest;
    for (const auto& [bucket, idf] : sorted) {
      digest.update(&bucket, sizeof bucket);
      const float f = static_cast<float>(idf);
      digest.update(&f, sizeof f);
    }
    idf_digest_ = digest.hex_digest();
    idf_.insert(sorted.begin(), sorted.end());
  }

  double idf(std::uint64_t bucket) const {
    auto it = idf_.find(bucket);
    return it == idf_.end() ? max_idf_ : it->second;
  }

  Vector embed_one(std::string_view text) const {
    std::vector<Feature> feats;
    features(text, feats);
    // Term frequency per full feature hash (sorted, so the accumulation order is fixed).
    std::sort(feats.begin(), feats.end(), [](const Feature& x, const Feature& y) { return x.hash < y.hash; });
    std::vector<std::pair<std::uint64_t, double>> buckets;  // (bucket, signed weight)
    buckets.reserve(feats.size());
    for (std::size_t i = 0; i < feats.size();) {
      std::size_t j = i;
      while (j < feats.size() && feats[j].hash == feats[i].hash) ++j;
      const double count = static_cast<double>(j - i);
      const FeatureType type = feats[i].type;
      const double type_weight = type == FeatureType::kUnigram  ? options_.unigram_weight
                                 : type == FeatureType::kBigram ? options_.bigram_weight
                                                                : options_.chargram_weight;
      if (type_weight != 0.0) {
        const std::uint64_t hash = feats[i].hash;
        const std::uint64_t bucket = hash & mask_;
        const double sign = (hash >> 63) ? -1.0 : 1.0;
        buckets.emplace_back(bucket, sign * (1.0 + std::log(count)) * idf(bucket) * type_weight);
      }
      i = j;
    }
    std::stable_sort(buckets.begin(), buckets.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    // Merge equal buckets in order.
    std::size_t out = 0;
    for (std::size_t i = 0; i < buckets.size(); ++i) {
      if (out > 0 && buckets[out - 1].first == buckets[i].first) {
        buckets[out - 1].second += buckets[i].second;
      } else {
        buckets[out++] = buckets[i];
      }
    }
    buckets.resize(out);
    std::vector<double> acc(options_.dim, 0.0);
    for (const auto& [bucket, weight] : buckets) {
      if (weight == 0.0) continue;
      // Component j of bucket b: +1 / 0 / -1 with probabilities 1/6, 2/3, 1/6, from hash(seed, b, j):
      // eight components per 64-bit draw, one byte each.
      std::uint64_t state = splitmix64(bucket ^ (options_.seed * 0x9e3779b97f4a7c15ULL));
      std::uint64_t draw = 0;
      for (int j = 0; j < options_.dim; ++j) {
        if ((j & 7) == 0) {
          state = splitmix64(state);
          draw = state;
        }
        const unsigned byte = static_cast<unsigned>(draw & 0xFF);
        draw >>= 8;
        if (byte < 43) acc[j] += weight;
        else if (byte < 86) acc[j] -= weight;
      }
    }
    Vector v(options_.dim);
    for (int j = 0; j < options_.dim; ++j) v[j] = static_cast<float>(acc[j]);
    l2_normalise(v);
    return v;
  }

  HashedEmbedderOptions options_;
  std::uint64_t mask_ = 0;
  std::unordered_map<std::uint64_t, double> idf_;
  double max_idf_ = 1.0;
  std::string idf_digest_;
  std::string id_;
};

}  // namespace

void l2_normalise(Vector& v) {
  double sum = 0.0;
  for (float x : v) sum += static_cast<double>(x) * x;
  if (sum <= 0.0) return;
  const double inv = 1.0 / std::sqrt(sum);
  for (float& x : v) x = static_cast<float>(x * inv);
}

std::unique_ptr<Embedder> make_hashed_embedder(const HashedEmbedderOptions& options) {
  return std::make_unique<HashedEmbedder>(options);
}

}  // namespace nadine::memory
