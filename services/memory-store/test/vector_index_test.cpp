#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "nadine/memory/embedder.h"
#include "nadine/memory/vector_index.h"

using namespace nadine::memory;
namespace fs = std::filesystem;

namespace {
std::vector<Vector> random_vectors(int n, int dim, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  std::vector<Vector> out(n, Vector(dim));
  for (auto& v : out) {
    for (auto& x : v) x = g(rng);
    l2_normalise(v);
  }
  return out;
}

fs::path temp_dir(const std::string& name) {
  auto dir = fs::path(NADINE_BINARY_DIR) / "test-tmp" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}
}  // namespace

TEST_CASE("flat index finds the exact nearest neighbours, best first", "[index]") {
  VectorIndex index({.dim = 16});
  auto vs = random_vectors(200, 16, 1);
  for (std::size_t i = 0; i < vs.size(); ++i) REQUIRE(index.upsert(i + 1, vs[i]).ok());
  auto hits = index.search(vs[42].data(), 5);
  REQUIRE(hits.size() == 5);
  CHECK(hits[0].label == 43);
  CHECK(hits[0].score == Approx(1.0f).margin(1e-5));
  for (std::size_t i = 1; i < hits.size(); ++i) CHECK(hits[i - 1].score >= hits[i].score);
  CHECK_FALSE(index.uses_hnsw());
}

TEST_CASE("index refuses a vector of the wrong dimension", "[index]") {
  VectorIndex index({.dim = 8});
  auto st = index.upsert(1, Vector(7, 0.1f));
  REQUIRE_FALSE(st.ok());
  CHECK(index.size() == 0);
}

TEST_CASE("fewer vectors than k gives fewer results, not garbage", "[index]") {
  VectorIndex index({.dim = 8});
  auto vs = random_vectors(3, 8, 2);
  for (std::size_t i = 0; i < 3; ++i) REQUIRE(index.upsert(i + 10, vs[i]).ok());
  CHECK(index.search(vs[0].data(), 10).size() == 3);
  VectorIndex empty({.dim = 8});
  CHECK(empty.search(vs[0].data(), 5).empty());
}

TEST_CASE("index moves to HNSW at its threshold, keeps recall, grows and compacts", "[index]") {
  VectorIndex::Options o{.dim = 32, .hnsw_threshold = 100};
  VectorIndex index(o);
  auto vs = random_vectors(1200, 32, 3);
  for (std::size_t i = 0; i < vs.size(); ++i) REQUIRE(index.upsert(i + 1, vs[i]).ok());
  CHECK(index.uses_hnsw());
  CHECK(index.size() == 1200);
  int found = 0;
  for (int q = 0; q < 50; ++q) {
    auto hits = index.search(vs[q * 7].data(), 1);
    found += (!hits.empty() && hits[0].label == static_cast<std::uint64_t>(q * 7 + 1));
  }
  CHECK(found >= 48);
  // Delete 40%: compaction kicks in at 25%, and deleted labels never come back.
  for (std::uint64_t l = 1; l <= 480; ++l) REQUIRE(index.remove(l));
  CHECK(index.size() == 720);
  CHECK_FALSE(index.remove(1));
  for (int q = 0; q < 20; ++q) {
    for (auto& h : index.search(vs[q].data(), 10)) CHECK(h.label > 480);
  }
}

TEST_CASE("an existing label is updated in place", "[index]") {
  VectorIndex index({.dim = 8, .hnsw_threshold = 0});
  auto vs = random_vectors(2, 8, 4);
  REQUIRE(index.upsert(7, vs[0]).ok());
  REQUIRE(index.upsert(7, vs[1]).ok());
  CHECK(index.size() == 1);
  auto hits = index.search(vs[1].data(), 1);
  REQUIRE(hits.size() == 1);
  CHECK(hits[0].score == Approx(1.0f).margin(1e-5));
}

TEST_CASE("snapshots round-trip in both formats; corrupt, truncated and foreign files are refused", "[index]") {
  const auto dir = temp_dir("index_snapshots");
  for (std::size_t threshold : {std::size_t{5000}, std::size_t{0}}) {
    VectorIndex index({.dim = 16, .hnsw_threshold = threshold});
    auto vs = random_vectors(300, 16, 5);
    for (std::size_t i = 0; i < vs.size(); ++i) REQUIRE(index.upsert(i + 100, vs[i]).ok());
    const fs::path file = dir / ("space_1.1" + index.file_extension());
    auto digest = index.save(file);
    REQUIRE(digest.ok());
    CHECK(digest->size() == 64);
    CHECK_FALSE(fs::exists(file.string() + ".tmp"));
    auto loaded = VectorIndex::load(file, {.dim = 16, .hnsw_threshold = threshold});
    REQUIRE(loaded.ok());
    CHECK((*loaded)->size() == 300);
    CHECK((*loaded)->max_label() == 399);
    CHECK((*loaded)->search(vs[10].data(), 1)[0].label == 110);
    // Wrong dimension.
    CHECK_FALSE(VectorIndex::load(file, {.dim = 8, .hnsw_threshold = threshold}).ok());
    // Truncated.
    fs::resize_file(file, fs::file_size(file) / 2);
    CHECK_FALSE(VectorIndex::load(file, {.dim = 16, .hnsw_threshold = threshold}).ok());
    // Garbage.
    {
      std::ofstream out(file, std::ios::binary | std::ios::trunc);
      out << std::string(4096, '\x7f');
    }
    CHECK_FALSE(VectorIndex::load(file, {.dim = 16, .hnsw_threshold = threshold}).ok());
  }
}

TEST_CASE("searches run concurrently with adds, resizes and deletes", "[index][concurrency]") {
  VectorIndex index({.dim = 16, .hnsw_threshold = 50});
  auto vs = random_vectors(3000, 16, 6);
  std::atomic<bool> done{false};
  std::atomic<long> searches{0};
  std::atomic<bool> bad_label{false};
  std::vector<std::thread> readers;
  for (int t = 0; t < 3; ++t) {
    readers.emplace_back([&, t] {
      std::size_t q = t;
      while (!done) {
        auto hits = index.search(vs[q % vs.size()].data(), 5);
        for (auto& h : hits)
          if (h.label < 1 || h.label > vs.size()) bad_label = true;
        ++searches;
        ++q;
      }
    });
  }
  for (std::size_t i = 0; i < vs.size(); ++i) {
    REQUIRE(index.upsert(i + 1, vs[i]).ok());
    if (i % 10 == 9) index.remove(i - 4);
  }
  done = true;
  for (auto& r : readers) r.join();
  CHECK(index.size() == 3000 - 300);
  CHECK(searches > 0);
  CHECK_FALSE(bad_label);
}
