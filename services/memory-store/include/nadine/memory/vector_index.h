#pragma once
// One vector space: cosine (inner product on normalised vectors) nearest neighbours, labels = memory
// ids. Small spaces are scanned exactly; at `hnsw_threshold` vectors the space moves to an hnswlib
// HNSW graph. Thread safe: searches and saves share a lock, changes take it exclusively (hnswlib
// 0.6.2 is not safe to search during addPoint/resizeIndex/markDelete). This header keeps hnswlib out
// of every other translation unit (it defines non-inline symbols).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "nadine/common/result.h"

namespace nadine::memory {

struct VectorHit {
  std::uint64_t label = 0;
  float score = 0.0f;  // cosine similarity
};

class VectorIndex {
 public:
  struct Options {
    int dim = 256;
    std::size_t hnsw_threshold = 5000;  // 0: always HNSW
    std::size_t m = 16;
    std::size_t ef_construction = 200;
    std::size_t ef_search = 80;
    double compact_ratio = 0.25;  // rebuild the HNSW graph when deleted / total exceeds this
  };

  explicit VectorIndex(Options options);
  ~VectorIndex();
  VectorIndex(const VectorIndex&) = delete;
  VectorIndex& operator=(const VectorIndex&) = delete;

  // Adds or replaces the vector of `label`. A vector of another dimension is refused.
  Status upsert(std::uint64_t label, const std::vector<float>& vector);
  bool remove(std::uint64_t label);
  // Best first; fewer than k results is normal.
  std::vector<VectorHit> search(const float* query, std::size_t k) const;
  // Exact scan over live vectors whatever the mode (for recall measurements).
  std::vector<VectorHit> exact_search(const float* query, std::size_t k) const;

  std::size_t size() const;
  bool uses_hnsw() const;
  std::uint64_t max_label() const;
  std::vector<std::uint64_t> labels() const;
  std::size_t memory_bytes() const;
  int dim() const { return options_.dim; }
  // ".flat" or ".hnsw": the file format save() writes in the current mode.
  std::string file_extension() const;

  // Atomic snapshot: <path>.tmp written, checked, fsynced, renamed to <path>, directory fsynced.
  // Returns the sha256 of the bytes on disk.
  Result<std::string> save(const std::filesystem::path& path) const;
  // Loads a snapshot written by save(); any inconsistency is an error (the caller rebuilds).
  static Result<std::unique_ptr<VectorIndex>> load(const std::filesystem::path& path, Options options);

 private:
  struct Impl;
  Options options_;
  std::unique_ptr<Impl> impl_;
};

// fsync helpers shared with the store.
Status fsync_file(const std::filesystem::path& path);
Status fsync_directory(const std::filesystem::path& dir);

}  // namespace nadine::memory
