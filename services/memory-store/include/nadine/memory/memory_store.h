#pragma once
// MemoryStore: knowledge chunks and per-user episodic memory with hybrid (dense + BM25) retrieval.
// SQLite (WAL) is the source of truth; vector indexes are derived caches rebuilt from it when
// missing, stale or corrupt. One writer at a time (internal mutex), any number of concurrent readers.
// Isolation: each user has their own space (own index, own FTS5 table) and every SQL read of
// episodic rows filters on that user's space and user_id.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "nadine/common/clock.h"
#include "nadine/common/result.h"
#include "nadine/memory/embedder.h"
#include "nadine/memory/memory_config.h"

namespace nadine::memory {

enum class MemoryKind { kKnowledge, kEpisodic };
enum class RetrievalMode { kHybrid, kDense, kBm25 };

struct TurnInput {
  std::string turn_id;     // globally unique; a known id is a no-op
  std::string user_id;
  std::string session_id;
  std::string role;        // user | assistant
  std::string text;
  std::int64_t stamp_ns = 0;  // Unix ns
  std::string speaker;     // optional display name; default: user_id for user turns, robot_name otherwise
  bool session_end = false;   // closes the session after this turn (tail segment)
};

struct AppendResult {
  int accepted = 0;
  int duplicates = 0;
  int segments_created = 0;
  std::vector<std::int64_t> segment_ids;
};

struct RetrieveRequest {
  std::string user_id;     // required for episodic results
  std::string query;
  int k = 0;               // 0: config k
  bool knowledge = true;
  bool episodic = true;
  bool recency_rerank = false;
  RetrievalMode mode = RetrievalMode::kHybrid;
  const std::vector<float>* query_vector = nullptr;  // precomputed (benchmarks); else embedded here
};

struct Passage {
  std::int64_t memory_id = 0;
  MemoryKind kind = MemoryKind::kKnowledge;
  std::string text;
  double score = 0.0;          // fused (or re-ranked) score, higher is better
  double dense_score = 0.0;    // cosine, when in the dense list
  int dense_rank = 0;          // 1-based, 0 = not in that list
  int bm25_rank = 0;
  std::string source;          // knowledge: document name; episodic: session id
  std::string user_id;
  std::string session_id;
  std::int64_t first_stamp_ns = 0;
  std::int64_t last_stamp_ns = 0;
  std::vector<std::string> turn_ids;
  std::string lists() const { return dense_rank && bm25_rank ? "both" : dense_rank ? "dense" : "bm25"; }
};

struct RetrieveResult {
  std::vector<Passage> knowledge;
  std::vector<Passage> episodic;
  bool degraded = false;  // a list was missing (embedder down, space re-embedding, FTS error)
};

struct DocumentInput {
  std::string name;
  std::string text;  // plain text, UTF-8
  std::string mime_type = "text/plain";
};

struct IngestResult {
  int documents = 0;  // new or changed
  int unchanged = 0;
  int chunks = 0;     // chunks written
};

struct SegmentInfo {
  std::int64_t memory_id = 0;
  std::string user_id;
  std::string session_id;
  std::string kind;  // episode | fact
  std::string text;
  std::int64_t first_stamp_ns = 0;
  std::int64_t last_stamp_ns = 0;
  std::vector<std::string> turn_ids;
};

struct ListResult {
  std::vector<SegmentInfo> segments;
  int total = 0;
};

struct ForgetResult {
  int turns_deleted = 0;
  int segments_deleted = 0;
  int files_deleted = 0;
};

struct StoreStats {
  int users = 0, sessions = 0, turns = 0, segments = 0, knowledge_chunks = 0, documents = 0;
  std::string embedder;
  int dimension = 0;
  std::int64_t database_bytes = 0;
  std::int64_t index_bytes = 0;
  int spaces = 0;
  int hnsw_spaces = 0;
  // Degraded-mode and repair counters since open.
  std::int64_t index_rebuilds = 0;
  std::int64_t index_repairs = 0;
  std::int64_t bm25_only_queries = 0;
  std::int64_t dense_only_queries = 0;
  std::int64_t embed_failures = 0;
};

// Everything that remains about one user, counted (0 everywhere after forget).
struct UserFootprint {
  std::int64_t user_rows = 0, session_rows = 0, turn_rows = 0, memory_rows = 0, vector_rows = 0,
               space_rows = 0, fts_tables = 0, fts_rows_matching = 0, snapshot_rows = 0, index_files = 0,
               loaded_index_entries = 0;
  std::int64_t total() const {
    return user_rows + session_rows + turn_rows + memory_rows + vector_rows + space_rows + fts_tables +
           fts_rows_matching + snapshot_rows + index_files + loaded_index_entries;
  }
};

struct MemoryEvent {
  std::string user_id;
  std::string kind;  // segment | forget
  std::int64_t memory_id = 0;
  std::int64_t stamp_ns = 0;
};

class MemoryStore {
 public:
  // Opens or creates <data_dir>/memory.db. A file that is not a valid database is refused and left
  // untouched. `embedder` defaults to the one the config names; `wall_clock` to the system clock
  // (Unix ns).
  static Result<std::unique_ptr<MemoryStore>> open(const MemoryConfig& config, std::unique_ptr<Embedder> embedder = nullptr,
                                                   const Clock* wall_clock = nullptr);
  ~MemoryStore();
  MemoryStore(const MemoryStore&) = delete;
  MemoryStore& operator=(const MemoryStore&) = delete;

  Result<AppendResult> append_turns(const std::vector<TurnInput>& turns);
  // Closes a session explicitly: its tail becomes a segment. Returns segments created (0 or 1).
  Result<int> end_session(const std::string& user_id, const std::string& session_id);
  // Closes sessions whose last turn is older than session_idle_s.
  Result<int> close_idle_sessions();
  Result<IngestResult> ingest_document(const DocumentInput& document);
  // A free-standing memory in a user's space (profile facts, synthetic load).
  Result<std::int64_t> add_user_memory(const std::string& user_id, const std::string& text,
                                       std::int64_t stamp_ns, const std::string& kind = "fact");
  // Many at once, one transaction (benchmarks, imports); vectors may be given (same embedder).
  Result<std::vector<std::int64_t>> add_user_memories(const std::string& user_id, const std::vector<std::string>& texts,
                                                      std::int64_t stamp_ns, const std::vector<Vector>* vectors = nullptr);

  Result<RetrieveResult> retrieve(const RetrieveRequest& request);
  Result<ListResult> list_memories(const std::string& user_id, int limit = 100, int offset = 0);
  // JSON document with every row kept about the user: turns, sessions, segments, vectors.
  Result<std::string> export_user(const std::string& user_id, bool include_vectors = true);
  Result<ForgetResult> forget_user(const std::string& user_id);
  Result<StoreStats> stats();
  Result<UserFootprint> user_footprint(const std::string& user_id);
  Result<std::vector<std::string>> user_ids();
  // Index == vectors == memories == FTS rows for every space. Empty: consistent.
  Result<std::vector<std::string>> check_consistency();

  // Writes a snapshot of every space that changed since its last one.
  Status snapshot_all();
  // Flushes open sessions (if configured), snapshots, closes. Called by the destructor too.
  Status close();

  // Called (on the writer's thread) for every new segment and every forgotten user.
  void set_event_listener(std::function<void(const MemoryEvent&)> listener);

  const Embedder& embedder() const;
  const MemoryConfig& config() const;
  std::filesystem::path index_dir() const;
  // Searches one user's index with a vector, exactly and by the index (benchmarks).
  Result<std::pair<std::vector<std::int64_t>, std::vector<std::int64_t>>> search_user_vectors(
      const std::string& user_id, const std::vector<float>& query, int k);

  class Impl;

 private:
  explicit MemoryStore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace nadine::memory
