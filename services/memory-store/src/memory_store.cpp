#include "nadine/memory/memory_store.h"

#include <sqlite3.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>
#include <nlohmann/json.hpp>
#include <set>
#include <shared_mutex>
#include <unordered_map>
#include <unordered_set>

#include "nadine/common/log.h"
#include "nadine/memory/episode_windows.h"
#include "nadine/memory/sha256.h"
#include "nadine/memory/sqlite_db.h"
#include "nadine/memory/text_splitter.h"
#include "nadine/memory/text_tokenizer.h"
#include "nadine/memory/utf8.h"
#include "nadine/memory/vector_index.h"

namespace nadine::memory {
namespace fs = std::filesystem;

namespace {

constexpr int kSchemaVersion = 1;
constexpr const char* kKnowledgeSpace = "knowledge";

class WallClock final : public Clock {
 public:
  Nanos now() const override { return wall_clock_now(); }
};

std::string user_space_id(const std::string& user_id) { return "user:" + user_id; }
std::string fts_table(std::int64_t space_no) { return "fts_" + std::to_string(space_no); }

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT);
CREATE TABLE IF NOT EXISTS users(user_id TEXT PRIMARY KEY, created_at INTEGER);
CREATE TABLE IF NOT EXISTS spaces(space_no INTEGER PRIMARY KEY AUTOINCREMENT, space_id TEXT UNIQUE NOT NULL,
  kind TEXT NOT NULL, user_id TEXT NOT NULL DEFAULT '', embedder_id TEXT NOT NULL, dim INTEGER NOT NULL,
  created_at INTEGER);
CREATE TABLE IF NOT EXISTS sessions(user_id TEXT NOT NULL, session_id TEXT NOT NULL, started_stamp INTEGER,
  last_stamp INTEGER, message_count INTEGER NOT NULL DEFAULT 0, next_window_start INTEGER NOT NULL DEFAULT 0,
  covered_until INTEGER NOT NULL DEFAULT 0, closed INTEGER NOT NULL DEFAULT 0, PRIMARY KEY(user_id, session_id));
CREATE TABLE IF NOT EXISTS turns(turn_id TEXT PRIMARY KEY, user_id TEXT NOT NULL, session_id TEXT NOT NULL,
  seq INTEGER NOT NULL, role TEXT NOT NULL, speaker TEXT NOT NULL, text TEXT NOT NULL, stamp INTEGER NOT NULL,
  received_at INTEGER);
CREATE INDEX IF NOT EXISTS turns_by_session ON turns(user_id, session_id, seq);
CREATE TABLE IF NOT EXISTS memories(memory_id INTEGER PRIMARY KEY AUTOINCREMENT, space_no INTEGER NOT NULL,
  user_id TEXT NOT NULL DEFAULT '', kind TEXT NOT NULL, text TEXT NOT NULL, source_doc TEXT, start_index INTEGER,
  session_id TEXT, turn_ids TEXT, first_stamp INTEGER, last_stamp INTEGER, token_count INTEGER NOT NULL DEFAULT 0,
  importance REAL NOT NULL DEFAULT 0, created_at INTEGER, last_accessed INTEGER);
CREATE INDEX IF NOT EXISTS memories_by_space ON memories(space_no, memory_id);
CREATE INDEX IF NOT EXISTS memories_by_user ON memories(user_id);
CREATE INDEX IF NOT EXISTS memories_by_doc ON memories(space_no, source_doc);
CREATE TABLE IF NOT EXISTS vectors(memory_id INTEGER PRIMARY KEY, space_no INTEGER NOT NULL,
  embedder_id TEXT NOT NULL, dim INTEGER NOT NULL, vec BLOB NOT NULL);
CREATE INDEX IF NOT EXISTS vectors_by_space ON vectors(space_no);
CREATE TABLE IF NOT EXISTS documents(name TEXT PRIMARY KEY, sha256 TEXT NOT NULL, mime_type TEXT,
  chunk_count INTEGER, ingested_at INTEGER);
CREATE TABLE IF NOT EXISTS index_snapshots(space_no INTEGER NOT NULL, generation INTEGER NOT NULL, file TEXT NOT NULL,
  embedder_id TEXT NOT NULL, dim INTEGER NOT NULL, element_count INTEGER NOT NULL, max_memory_id INTEGER NOT NULL,
  sha256 TEXT NOT NULL, created_at INTEGER, PRIMARY KEY(space_no, generation));
)sql";

struct Space {
  std::int64_t no = 0;
  std::string id;
  MemoryKind kind = MemoryKind::kKnowledge;
  std::string user_id;
  std::string embedder_id;
  int dim = 0;
  std::unique_ptr<VectorIndex> index;  // set once at creation/load, never replaced while serving
  std::atomic<bool> dense_ready{true};
  int changes = 0;  // since the last snapshot (writer only)
  std::int64_t generation = 0;
};

struct PendingMemory {
  std::shared_ptr<Space> space;
  std::int64_t memory_id;
  std::string text;
  std::string kind;
};

std::string embedding_input(const std::string& kind, const std::string& text) {
  return kind == "episode" ? segment_embedding_text(text) : text;
}

struct Candidate {
  int dense_rank = 0;
  float dense_score = 0.0f;
  int bm25_rank = 0;
  double bm25_score = 0.0;
  double fused = 0.0;
};

std::vector<std::string> parse_id_list(const std::string& json_text) {
  std::vector<std::string> ids;
  if (json_text.empty()) return ids;
  try {
    auto j = nlohmann::json::parse(json_text);
    for (const auto& x : j)
      if (x.is_string()) ids.push_back(x.get<std::string>());
  } catch (const std::exception&) {
  }
  return ids;
}

}  // namespace

class MemoryStore::Impl {
 public:
  Impl(const MemoryConfig& config, std::unique_ptr<Embedder> embedder, const Clock* clock)
      : config_(config),
        embedder_(std::move(embedder)),
        clock_(clock ? clock : &wall_clock_),
        windower_(config.window_messages, config.overlap_messages) {}

  MemoryConfig config_;
  std::unique_ptr<Embedder> embedder_;
  WallClock wall_clock_;
  const Clock* clock_;
  EpisodeWindower windower_;
  std::optional<TextSplitter> splitter_;
  fs::path db_path_;
  fs::path index_dir_;

  std::mutex write_mu_;
  std::unique_ptr<SqliteDb> writer_;
  bool closed_ = false;

  std::mutex readers_mu_;
  std::vector<std::unique_ptr<SqliteDb>> idle_readers_;

  mutable std::shared_mutex spaces_mu_;
  std::unordered_map<std::string, std::shared_ptr<Space>> spaces_;

  std::atomic<std::int64_t> index_rebuilds_{0}, index_repairs_{0}, bm25_only_{0}, dense_only_{0}, embed_failures_{0};
  std::function<void(const MemoryEvent&)> listener_;

  // --- connections ---

  class ReaderLease {
   public:
    ReaderLease(Impl& impl) : impl_(impl) {
      std::lock_guard lock(impl_.readers_mu_);
      if (!impl_.idle_readers_.empty()) {
        db_ = std::move(impl_.idle_readers_.back());
        impl_.idle_readers_.pop_back();
      }
      if (!db_) {
        db_ = SqliteDb::open(impl_.db_path_, false);
        db_->exec("PRAGMA query_only=1");
      }
    }
    ~ReaderLease() {
      std::lock_guard lock(impl_.readers_mu_);
      impl_.idle_readers_.push_back(std::move(db_));
    }
    SqliteDb& db() { return *db_; }

   private:
    Impl& impl_;
    std::unique_ptr<SqliteDb> db_;
  };

  std::shared_ptr<Space> find_space(const std::string& space_id) const {
    std::shared_lock lock(spaces_mu_);
    auto it = spaces_.find(space_id);
    return it == spaces_.end() ? nullptr : it->second;
  }

  VectorIndex::Options index_options(int dim) const {
    VectorIndex::Options o;
    o.dim = dim;
    o.hnsw_threshold = static_cast<std::size_t>(config_.hnsw_threshold);
    o.m = static_cast<std::size_t>(config_.hnsw_m);
    o.ef_construction = static_cast<std::size_t>(config_.hnsw_ef_construction);
    o.ef_search = static_cast<std::size_t>(config_.hnsw_ef_search);
    return o;
  }

  // --- open ---

  Status open() {
    std::error_code ec;
    fs::create_directories(config_.data_dir, ec);
    if (ec) return make_error(ErrorCode::kIo, "cannot create data dir " + config_.data_dir + ": " + ec.message());
    db_path_ = fs::path(config_.data_dir) / "memory.db";
    index_dir_ = fs::path(config_.data_dir) / "index";
    fs::create_directories(index_dir_, ec);
    if (ec) return make_error(ErrorCode::kIo, "cannot create " + index_dir_.string() + ": " + ec.message());
    auto splitter = TextSplitter::create({static_cast<std::size_t>(config_.chunk_size),
                                          static_cast<std::size_t>(config_.chunk_overlap),
                                          {U"\n\n", U"\n", U" ", U""}});
    if (!splitter) return splitter.error();
    splitter_.emplace(std::move(*splitter));

    const bool existed = fs::exists(db_path_) && fs::file_size(db_path_, ec) > 0;
    try {
      writer_ = SqliteDb::open(db_path_, true);
    } catch (const SqliteError& e) {
      return make_error(ErrorCode::kIo, e.what());
    }
    if (existed) {
      // Checked before anything writes: a corrupt or foreign file is refused and left as it is.
      const std::string refuse = db_path_.string() + " is not a usable memory-store database";
      const std::string keep = "; it was not modified. Restore a backup or move it away to start empty.";
      try {
        if (config_.integrity_check != "off") {
          auto st = writer_->prepare(config_.integrity_check == "full" ? "PRAGMA integrity_check" : "PRAGMA quick_check");
          std::string first;
          int rows = 0;
          while (st.step()) {
            if (rows++ == 0) first = st.column_text(0);
          }
          if (rows != 1 || first != "ok") {
            writer_.reset();
            return make_error(ErrorCode::kMalformed, refuse + " (integrity check: " + first + ")" + keep);
          }
        }
        const auto has_meta = writer_->scalar_int("SELECT count(*) FROM sqlite_master WHERE type='table' AND name='meta'");
        if (!has_meta) {
          writer_.reset();
          return make_error(ErrorCode::kMalformed, refuse + " (no meta table: another program's database)" + keep);
        }
        auto st = writer_->prepare("SELECT value FROM meta WHERE key='schema_version'");
        const std::string version = st.step() ? st.column_text(0) : "";
        if (version != std::to_string(kSchemaVersion)) {
          writer_.reset();
          return make_error(ErrorCode::kMalformed, refuse + " (schema version '" + version + "', expected " +
                                                       std::to_string(kSchemaVersion) + ")" + keep);
        }
      } catch (const SqliteError& e) {
        writer_.reset();
        return make_error(ErrorCode::kMalformed, refuse + " (" + e.what() + ")" + keep);
      }
    }
    try {
      const std::string mode = [&] {
        auto st = writer_->prepare("PRAGMA journal_mode=WAL");
        return st.step() ? st.column_text(0) : std::string();
      }();
      if (mode != "wal") return make_error(ErrorCode::kIo, "cannot switch " + db_path_.string() + " to WAL (got '" + mode + "')");
      writer_->exec("PRAGMA synchronous=NORMAL; PRAGMA foreign_keys=ON; PRAGMA secure_delete=ON;");
      {
        SqliteTransaction tx(*writer_);
        writer_->exec(kSchema);
        writer_->prepare("INSERT OR IGNORE INTO meta(key, value) VALUES('schema_version', ?)")
            .bind(1, std::to_string(kSchemaVersion))
            .run();
        writer_->exec("INSERT OR IGNORE INTO meta(key, value) VALUES('created_by', 'nadine memory-store')");
        tx.commit();
      }
      return load_spaces();
    } catch (const SqliteError& e) {
      return make_error(ErrorCode::kIo, std::string("opening the memory database: ") + e.what());
    }
  }

  Status load_spaces() {
    std::vector<std::shared_ptr<Space>> loaded;
    {
      auto st = writer_->prepare("SELECT space_no, space_id, kind, user_id, embedder_id, dim FROM spaces ORDER BY space_no");
      while (st.step()) {
        auto s = std::make_shared<Space>();
        s->no = st.column_int(0);
        s->id = st.column_text(1);
        s->kind = st.column_text(2) == "knowledge" ? MemoryKind::kKnowledge : MemoryKind::kEpisodic;
        s->user_id = st.column_text(3);
        s->embedder_id = st.column_text(4);
        s->dim = static_cast<int>(st.column_int(5));
        loaded.push_back(s);
      }
    }
    for (auto& s : loaded) {
      if (s->embedder_id != embedder_->id() || s->dim != embedder_->dim()) {
        reembed_space(*s);
      } else {
        load_index(*s);
      }
      {
        std::unique_lock lock(spaces_mu_);
        spaces_[s->id] = s;
      }
    }
    std::unique_lock wl(write_mu_);
    backfill_vectors();
    for (auto& s : loaded) {
      if (s->changes > 0) {
        if (auto st = snapshot_space(*s); !st) log::warn("snapshot of space {} failed: {}", s->id, st.error().message);
      }
    }
    remove_unreferenced_index_files();
    return {};
  }

  std::vector<std::pair<std::int64_t, Vector>> space_vectors(const Space& s, bool with_values) {
    std::vector<std::pair<std::int64_t, Vector>> out;
    auto st = writer_->prepare(with_values ? "SELECT memory_id, vec FROM vectors WHERE space_no=? AND embedder_id=? ORDER BY memory_id"
                                           : "SELECT memory_id FROM vectors WHERE space_no=? AND embedder_id=? ORDER BY memory_id");
    st.bind(1, s.no).bind(2, s.embedder_id);
    while (st.step()) out.emplace_back(st.column_int(0), with_values ? st.column_floats(1) : Vector{});
    return out;
  }

  void rebuild_index(Space& s, const std::string& reason) {
    log::warn("rebuilding the vector index of space {} from SQLite: {}", s.id, reason);
    ++index_rebuilds_;
    s.index = std::make_unique<VectorIndex>(index_options(s.dim));
    for (auto& [id, vec] : space_vectors(s, true)) {
      if (auto st = s.index->upsert(static_cast<std::uint64_t>(id), vec); !st)
        log::warn("space {}: memory {} skipped: {}", s.id, id, st.error().message);
    }
    s.changes = std::max(s.changes, 1);
  }

  void load_index(Space& s) {
    auto st = writer_->prepare(
        "SELECT generation, file, embedder_id, dim, element_count, sha256 FROM index_snapshots "
        "WHERE space_no=? ORDER BY generation DESC LIMIT 1");
    st.bind(1, s.no);
    if (!st.step()) {
      const auto ids = space_vectors(s, false);
      if (ids.empty()) {
        s.index = std::make_unique<VectorIndex>(index_options(s.dim));
      } else {
        rebuild_index(s, "no snapshot recorded");
      }
      return;
    }
    s.generation = st.column_int(0);
    const fs::path file = index_dir_ / st.column_text(1);
    const std::string embedder_id = st.column_text(2);
    const int dim = static_cast<int>(st.column_int(3));
    const auto element_count = static_cast<std::size_t>(st.column_int(4));
    const std::string sha = st.column_text(5);
    std::string reason;
    std::unique_ptr<VectorIndex> index;
    if (!fs::exists(file)) {
      reason = "snapshot file " + file.filename().string() + " is missing";
    } else if (embedder_id != s.embedder_id || dim != s.dim) {
      reason = "snapshot was made by another embedder";
    } else if (auto digest = sha256_file(file); !digest || *digest != sha) {
      reason = "snapshot " + file.filename().string() + " fails its sha256 check (corrupt)";
    } else if (auto loaded = VectorIndex::load(file, index_options(s.dim)); !loaded) {
      reason = loaded.error().message;
    } else if ((*loaded)->size() != element_count) {
      reason = "snapshot holds " + std::to_string((*loaded)->size()) + " vectors, its row says " + std::to_string(element_count);
    } else {
      index = std::move(*loaded);
    }
    if (!index) {
      rebuild_index(s, reason);
      return;
    }
    // Repair what happened after the snapshot: vectors added (crash before the next snapshot) or removed.
    std::unordered_set<std::int64_t> live;
    for (auto& [id, unused] : space_vectors(s, false)) live.insert(id);
    std::size_t removed = 0, added = 0;
    for (auto label : index->labels()) {
      if (!live.count(static_cast<std::int64_t>(label))) {
        index->remove(label);
        ++removed;
      }
    }
    std::unordered_set<std::uint64_t> have;
    for (auto label : index->labels()) have.insert(label);
    std::vector<std::int64_t> missing;
    for (auto id : live)
      if (!have.count(static_cast<std::uint64_t>(id))) missing.push_back(id);
    if (!missing.empty()) {
      auto vq = writer_->prepare("SELECT vec FROM vectors WHERE memory_id=?");
      for (auto id : missing) {
        vq.bind(1, id);
        if (vq.step()) {
          if (index->upsert(static_cast<std::uint64_t>(id), vq.column_floats(0))) ++added;
        }
        vq.reset();
      }
    }
    if (removed || added) {
      ++index_repairs_;
      log::info("space {}: index snapshot was behind SQLite: {} added, {} removed", s.id, added, removed);
      s.changes = static_cast<int>(removed + added);
    }
    s.index = std::move(index);
  }

  // The configured embedder differs from the one that filled this space: embed every text again.
  void reembed_space(Space& s) {
    log::warn("space {} was embedded by '{}', the configured embedder is '{}': re-embedding", s.id, s.embedder_id,
              embedder_->id());
    std::vector<std::pair<std::int64_t, std::string>> rows;
    {
      auto st = writer_->prepare("SELECT memory_id, text, kind FROM memories WHERE space_no=? ORDER BY memory_id");
      st.bind(1, s.no);
      while (st.step()) rows.emplace_back(st.column_int(0), embedding_input(st.column_text(2), st.column_text(1)));
    }
    std::vector<Vector> vectors;
    for (std::size_t start = 0; start < rows.size(); start += 256) {
      std::vector<std::string> texts;
      for (std::size_t i = start; i < std::min(rows.size(), start + 256); ++i) texts.push_back(rows[i].second);
      auto batch = embedder_->embed(texts);
      if (!batch) {
        ++embed_failures_;
        log::warn("space {}: re-embedding failed ({}); it serves BM25 only until it succeeds", s.id, batch.error().message);
        s.index = std::make_unique<VectorIndex>(index_options(std::max(1, s.dim)));
        s.dense_ready = false;
        return;
      }
      for (auto& v : *batch) vectors.push_back(std::move(v));
    }
    SqliteTransaction tx(*writer_);
    writer_->prepare("DELETE FROM vectors WHERE space_no=?").bind(1, s.no).run();
    auto ins = writer_->prepare("INSERT INTO vectors(memory_id, space_no, embedder_id, dim, vec) VALUES(?,?,?,?,?)");
    for (std::size_t i = 0; i < rows.size(); ++i) {
      ins.bind(1, rows[i].first).bind(2, s.no).bind(3, embedder_->id()).bind(4, embedder_->dim());
      ins.bind_blob(5, vectors[i].data(), vectors[i].size() * sizeof(float));
      ins.run();
    }
    writer_->prepare("UPDATE spaces SET embedder_id=?, dim=? WHERE space_no=?")
        .bind(1, embedder_->id())
        .bind(2, embedder_->dim())
        .bind(3, s.no)
        .run();
    tx.commit();
    s.embedder_id = embedder_->id();
    s.dim = embedder_->dim();
    s.index = std::make_unique<VectorIndex>(index_options(s.dim));
    for (std::size_t i = 0; i < rows.size(); ++i) (void)s.index->upsert(static_cast<std::uint64_t>(rows[i].first), vectors[i]);
    s.changes = std::max(1, static_cast<int>(rows.size()));
    ++index_rebuilds_;
  }

  // Memories committed without a vector (crash after the commit, or the embedder was down).
  void backfill_vectors() {
    std::vector<PendingMemory> pending;
    auto st = writer_->prepare(
        "SELECT m.memory_id, m.text, s.space_id, m.kind FROM memories m JOIN spaces s ON s.space_no = m.space_no "
        "LEFT JOIN vectors v ON v.memory_id = m.memory_id WHERE v.memory_id IS NULL ORDER BY m.memory_id");
    while (st.step()) {
      auto space = find_space(st.column_text(2));
      if (space && space->dense_ready) pending.push_back({space, st.column_int(0), st.column_text(1), st.column_text(3)});
    }
    if (!pending.empty()) {
      log::info("embedding {} memories stored without a vector", pending.size());
      embed_and_index(pending);
    }
  }

  void remove_unreferenced_index_files() {
    std::set<std::string> referenced;
    auto st = writer_->prepare("SELECT file FROM index_snapshots");
    while (st.step()) referenced.insert(st.column_text(0));
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(index_dir_, ec)) {
      const std::string name = entry.path().filename().string();
      if (!referenced.count(name)) fs::remove(entry.path(), ec);
    }
  }

  // --- writing (write_mu_ held) ---

  std::shared_ptr<Space> get_or_create_space(const std::string& space_id, MemoryKind kind, const std::string& user_id,
                                             std::vector<std::shared_ptr<Space>>& created) {
    if (auto s = find_space(space_id)) return s;
    for (auto& s : created)
      if (s->id == space_id) return s;
    const std::int64_t now = clock_->now();
    if (kind == MemoryKind::kEpisodic) {
      writer_->prepare("INSERT OR IGNORE INTO users(user_id, created_at) VALUES(?, ?)").bind(1, user_id).bind(2, now).run();
    }
    writer_->prepare("INSERT INTO spaces(space_id, kind, user_id, embedder_id, dim, created_at) VALUES(?,?,?,?,?,?)")
        .bind(1, space_id)
        .bind(2, kind == MemoryKind::kKnowledge ? "knowledge" : "episodic")
        .bind(3, user_id)
        .bind(4, embedder_->id())
        .bind(5, embedder_->dim())
        .bind(6, now)
        .run();
    auto s = std::make_shared<Space>();
    s->no = writer_->last_insert_rowid();
    s->id = space_id;
    s->kind = kind;
    s->user_id = user_id;
    s->embedder_id = embedder_->id();
    s->dim = embedder_->dim();
    s->index = std::make_unique<VectorIndex>(index_options(s->dim));
    writer_->exec("CREATE VIRTUAL TABLE " + fts_table(s->no) +
                  " USING fts5(text, tokenize='unicode61 remove_diacritics 2')");
    created.push_back(s);
    return s;
  }

  void publish_spaces(std::vector<std::shared_ptr<Space>>& created) {
    std::unique_lock lock(spaces_mu_);
    for (auto& s : created) spaces_[s->id] = s;
    created.clear();
  }

  std::int64_t insert_memory(const Space& s, const std::string& kind, const std::string& text,
                             const std::string& source_doc, std::int64_t start_index, const std::string& session_id,
                             const std::string& turn_ids_json, std::int64_t first_stamp, std::int64_t last_stamp) {
    const std::int64_t now = clock_->now();
    const auto tokens = content_tokens(text);
    auto st = writer_->prepare(
        "INSERT INTO memories(space_no, user_id, kind, text, source_doc, start_index, session_id, turn_ids, "
        "first_stamp, last_stamp, token_count, created_at, last_accessed) VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?)");
    st.bind(1, s.no).bind(2, s.user_id).bind(3, kind).bind(4, text);
    if (source_doc.empty()) st.bind_null(5); else st.bind(5, source_doc);
    st.bind(6, start_index);
    if (session_id.empty()) st.bind_null(7); else st.bind(7, session_id);
    st.bind(8, turn_ids_json).bind(9, first_stamp).bind(10, last_stamp);
    st.bind(11, static_cast<std::int64_t>(tokens.size())).bind(12, now).bind(13, now);
    st.run();
    const std::int64_t id = writer_->last_insert_rowid();
    writer_->prepare("INSERT INTO " + fts_table(s.no) + "(rowid, text) VALUES(?, ?)").bind(1, id).bind(2, text).run();
    return id;
  }

  std::int64_t create_segment(const Space& s, const std::string& user_id, const std::string& session_id,
                              std::int64_t session_start, WindowRange range) {
    auto st = writer_->prepare(
        "SELECT turn_id, speaker, text, stamp FROM turns WHERE user_id=? AND session_id=? AND seq>=? AND seq<? ORDER BY seq");
    st.bind(1, user_id).bind(2, session_id).bind(3, range.begin).bind(4, range.end);
    std::vector<SegmentLine> lines;
    nlohmann::json ids = nlohmann::json::array();
    std::int64_t first = 0, last = 0;
    while (st.step()) {
      if (lines.empty()) first = st.column_int(3);
      last = st.column_int(3);
      ids.push_back(st.column_text(0));
      lines.push_back({st.column_text(1), st.column_text(2)});
    }
    return insert_memory(s, "episode", format_segment_text(session_start, lines), "", 0, session_id, ids.dump(), first,
                         last);
  }

  struct SessionRow {
    bool exists = false;
    std::int64_t started = 0, last = 0;
    bool closed = false;
    WindowState window;
  };

  SessionRow read_session(const std::string& user_id, const std::string& session_id) {
    SessionRow row;
    auto st = writer_->prepare(
        "SELECT started_stamp, last_stamp, message_count, next_window_start, covered_until, closed FROM sessions "
        "WHERE user_id=? AND session_id=?");
    st.bind(1, user_id).bind(2, session_id);
    if (st.step()) {
      row.exists = true;
      row.started = st.column_int(0);
      row.last = st.column_int(1);
      row.window.message_count = st.column_int(2);
      row.window.next_window_start = st.column_int(3);
      row.window.covered_until = st.column_int(4);
      row.closed = st.column_int(5) != 0;
    }
    return row;
  }

  void write_session(const std::string& user_id, const std::string& session_id, const SessionRow& row) {
    writer_->prepare(
               "INSERT INTO sessions(user_id, session_id, started_stamp, last_stamp, message_count, next_window_start, "
               "covered_until, closed) VALUES(?,?,?,?,?,?,?,?) ON CONFLICT(user_id, session_id) DO UPDATE SET "
               "last_stamp=excluded.last_stamp, message_count=excluded.message_count, "
               "next_window_start=excluded.next_window_start, covered_until=excluded.covered_until, closed=excluded.closed")
        .bind(1, user_id)
        .bind(2, session_id)
        .bind(3, row.started)
        .bind(4, row.last)
        .bind(5, row.window.message_count)
        .bind(6, row.window.next_window_start)
        .bind(7, row.window.covered_until)
        .bind(8, row.closed ? 1 : 0)
        .run();
  }

  // Inside a transaction: closes one session, maybe creating its tail segment.
  int end_session_in_tx(const std::string& user_id, const std::string& session_id,
                        std::vector<std::shared_ptr<Space>>& created, std::vector<PendingMemory>& pending) {
    SessionRow row = read_session(user_id, session_id);
    if (!row.exists || row.closed) return 0;
    int segments = 0;
    if (auto range = windower_.on_session_end(row.window)) {
      auto space = get_or_create_space(user_space_id(user_id), MemoryKind::kEpisodic, user_id, created);
      const auto id = create_segment(*space, user_id, session_id, row.started, *range);
      pending.push_back({space, id, {}, "episode"});
      ++segments;
    }
    row.closed = true;
    write_session(user_id, session_id, row);
    return segments;
  }

  // Inside a transaction, before a new turn of `session_id` is stored: a user is in one session at
  // a time, so a turn of another session means the earlier ones are over even if their end was
  // never announced (the agent was killed mid-session). Their tails are flushed now instead of
  // after session_idle_s. A session with a turn later than `stamp` is left alone: the arriving
  // turn is a late one of an older session, not the start of a new one.
  int end_superseded_sessions_in_tx(const std::string& user_id, const std::string& session_id, std::int64_t stamp,
                                    std::vector<std::shared_ptr<Space>>& created, std::vector<PendingMemory>& pending) {
    std::vector<std::string> superseded;
    {
      auto st = writer_->prepare(
          "SELECT session_id FROM sessions WHERE user_id=? AND session_id<>? AND closed=0 AND last_stamp<=? "
          "ORDER BY last_stamp, session_id");
      st.bind(1, user_id).bind(2, session_id).bind(3, stamp);
      while (st.step()) superseded.push_back(st.column_text(0));
    }
    int segments = 0;
    for (const auto& old_session : superseded) segments += end_session_in_tx(user_id, old_session, created, pending);
    return segments;
  }

  void fill_pending_texts(std::vector<PendingMemory>& pending) {
    auto st = writer_->prepare("SELECT text, kind FROM memories WHERE memory_id=?");
    for (auto& p : pending) {
      if (!p.text.empty() && !p.kind.empty()) continue;
      st.bind(1, p.memory_id);
      if (st.step()) {
        p.text = st.column_text(0);
        p.kind = st.column_text(1);
      }
      st.reset();
    }
  }

  // After the memories are committed: vectors into SQLite, then into the indexes.
  void embed_and_index(std::vector<PendingMemory>& pending, const std::vector<Vector>* given = nullptr) {
    if (pending.empty()) return;
    fill_pending_texts(pending);
    std::vector<Vector> vectors;
    if (given) {
      vectors = *given;
    } else {
      std::vector<std::string> texts;
      texts.reserve(pending.size());
      for (auto& p : pending) texts.push_back(embedding_input(p.kind, p.text));
      auto embedded = embedder_->embed(texts);
      if (!embedded) {
        ++embed_failures_;
        log::warn("embedding {} new memories failed ({}); they are searchable by BM25 and get vectors later",
                  pending.size(), embedded.error().message);
        return;
      }
      vectors = std::move(*embedded);
    }
    {
      SqliteTransaction tx(*writer_);
      auto ins = writer_->prepare(
          "INSERT OR REPLACE INTO vectors(memory_id, space_no, embedder_id, dim, vec) VALUES(?,?,?,?,?)");
      for (std::size_t i = 0; i < pending.size(); ++i) {
        ins.bind(1, pending[i].memory_id).bind(2, pending[i].space->no).bind(3, embedder_->id());
        ins.bind(4, static_cast<int>(vectors[i].size()));
        ins.bind_blob(5, vectors[i].data(), vectors[i].size() * sizeof(float));
        ins.run();
      }
      tx.commit();
    }
    std::set<Space*> touched;
    for (std::size_t i = 0; i < pending.size(); ++i) {
      Space& s = *pending[i].space;
      if (s.embedder_id != embedder_->id() || !s.dense_ready) continue;  // never mix embedders in one index
      if (auto st = s.index->upsert(static_cast<std::uint64_t>(pending[i].memory_id), vectors[i]); !st) {
        log::warn("space {}: vector of memory {} refused: {}", s.id, pending[i].memory_id, st.error().message);
        continue;
      }
      ++s.changes;
      touched.insert(&s);
    }
    for (Space* s : touched) {
      if (s->changes >= config_.snapshot_every) {
        if (auto st = snapshot_space(*s); !st) log::warn("snapshot of space {} failed: {}", s->id, st.error().message);
      }
    }
  }

  Status snapshot_space(Space& s) {
    const std::int64_t gen = s.generation + 1;
    const std::string name = "space_" + std::to_string(s.no) + "." + std::to_string(gen) + s.index->file_extension();
    auto digest = s.index->save(index_dir_ / name);
    if (!digest) return digest.error();
    try {
      SqliteTransaction tx(*writer_);
      const std::int64_t max_id = [&] {
        auto st = writer_->prepare("SELECT coalesce(max(memory_id), 0) FROM vectors WHERE space_no=?");
        st.bind(1, s.no);
        return st.step() ? st.column_int(0) : 0;
      }();
      writer_->prepare(
                 "INSERT OR REPLACE INTO index_snapshots(space_no, generation, file, embedder_id, dim, element_count, "
                 "max_memory_id, sha256, created_at) VALUES(?,?,?,?,?,?,?,?,?)")
          .bind(1, s.no)
          .bind(2, gen)
          .bind(3, name)
          .bind(4, s.embedder_id)
          .bind(5, s.dim)
          .bind(6, static_cast<std::int64_t>(s.index->size()))
          .bind(7, max_id)
          .bind(8, *digest)
          .bind(9, clock_->now())
          .run();
      // Keep the previous generation as a fallback; older ones go.
      std::vector<std::string> old_files;
      {
        auto st = writer_->prepare("SELECT file FROM index_snapshots WHERE space_no=? AND generation<?");
        st.bind(1, s.no).bind(2, gen - 1);
        while (st.step()) old_files.push_back(st.column_text(0));
      }
      writer_->prepare("DELETE FROM index_snapshots WHERE space_no=? AND generation<?").bind(1, s.no).bind(2, gen - 1).run();
      tx.commit();
      std::error_code ec;
      for (const auto& f : old_files) fs::remove(index_dir_ / f, ec);
    } catch (const SqliteError& e) {
      return make_error(ErrorCode::kIo, std::string("recording snapshot: ") + e.what());
    }
    s.generation = gen;
    s.changes = 0;
    return {};
  }

  void notify(const std::vector<MemoryEvent>& events) {
    if (!listener_) return;
    for (const auto& e : events) listener_(e);
  }

  // --- reading ---

  std::vector<std::pair<std::int64_t, double>> bm25_candidates(SqliteDb& db, const Space& s,
                                                               const std::vector<std::string>& query_tokens,
                                                               std::size_t limit) {
    std::vector<std::pair<std::int64_t, double>> out;
    const std::string expr = fts5_match_expression(query_tokens);
    if (expr.empty()) return out;
    std::int64_t n_docs = 0;
    double avgdl = 1.0;
    {
      auto st = db.prepare("SELECT count(*), coalesce(avg(token_count), 1) FROM memories WHERE space_no=?");
      st.bind(1, s.no);
      if (st.step()) {
        n_docs = st.column_int(0);
        avgdl = std::max(1.0, st.column_double(1));
      }
    }
    if (n_docs == 0) return out;
    const std::string table = fts_table(s.no);
    if (n_docs >= config_.bm25_rescore_below) {
      auto st = db.prepare("SELECT rowid, bm25(" + table + ") FROM " + table + " WHERE " + table +
                           " MATCH ? ORDER BY bm25(" + table + "), rowid LIMIT ?");
      st.bind(1, expr).bind(2, static_cast<std::int64_t>(limit));
      while (st.step()) out.emplace_back(st.column_int(0), -st.column_double(1));
      return out;
    }
    // Small space: FTS5's IDF collapses to ~0 for terms in half the rows; re-score with Lucene's IDF.
    std::set<std::string> terms(query_tokens.begin(), query_tokens.end());
    struct Doc {
      std::int64_t id;
      std::map<std::string, int> tf;
      std::size_t dl;
    };
    std::vector<Doc> docs;
    {
      auto st = db.prepare("SELECT m.memory_id, m.text FROM " + table + " f JOIN memories m ON m.memory_id = f.rowid WHERE " +
                           table + " MATCH ? AND m.space_no = ?");
      st.bind(1, expr).bind(2, s.no);
      while (st.step()) {
        Doc d{st.column_int(0), {}, 0};
        const auto tokens = content_tokens(st.column_text(1));
        d.dl = tokens.size();
        for (const auto& t : tokens)
          if (terms.count(t)) ++d.tf[t];
        docs.push_back(std::move(d));
      }
    }
    std::map<std::string, int> df;
    for (const auto& d : docs)
      for (const auto& [t, c] : d.tf) ++df[t];
    constexpr double k1 = 1.2, b = 0.75;
    for (const auto& d : docs) {
      double score = 0.0;
      for (const auto& [t, tf] : d.tf) {
        const double n = df[t];
        const double idf = std::log(1.0 + (static_cast<double>(n_docs) - n + 0.5) / (n + 0.5));
        score += idf * tf * (k1 + 1) / (tf + k1 * (1 - b + b * static_cast<double>(d.dl) / avgdl));
      }
      if (score > 0) out.emplace_back(d.id, score);
    }
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b2) {
      return a.second != b2.second ? a.second > b2.second : a.first < b2.first;
    });
    if (out.size() > limit) out.resize(limit);
    return out;
  }

  std::vector<Passage> search_space(SqliteDb& db, const std::shared_ptr<Space>& space, const RetrieveRequest& req,
                                    const Vector* qvec, const std::vector<std::string>& query_tokens, int k,
                                    bool& degraded) {
    const std::size_t kprime = static_cast<std::size_t>(std::max(config_.min_candidates, config_.candidate_factor * k));
    std::unordered_map<std::int64_t, Candidate> cands;
    const bool want_dense = req.mode != RetrievalMode::kBm25;
    const bool want_bm25 = req.mode != RetrievalMode::kDense;
    bool have_dense = false;
    if (want_dense) {
      if (qvec && space->dense_ready && space->embedder_id == embedder_->id() &&
          static_cast<int>(qvec->size()) == space->dim) {
        const auto hits = space->index->search(qvec->data(), kprime);
        for (std::size_t i = 0; i < hits.size(); ++i) {
          auto& c = cands[static_cast<std::int64_t>(hits[i].label)];
          c.dense_rank = static_cast<int>(i) + 1;
          c.dense_score = hits[i].score;
          c.fused += config_.dense_weight / (config_.rrf_k + c.dense_rank);
        }
        have_dense = true;
      } else if (space->index->size() > 0 || !space->dense_ready) {
        degraded = true;
      }
    }
    if (want_bm25) {
      try {
        const auto hits = bm25_candidates(db, *space, query_tokens, kprime);
        for (std::size_t i = 0; i < hits.size(); ++i) {
          auto& c = cands[hits[i].first];
          c.bm25_rank = static_cast<int>(i) + 1;
          c.bm25_score = hits[i].second;
          c.fused += config_.bm25_weight / (config_.rrf_k + c.bm25_rank);
        }
      } catch (const SqliteError& e) {
        // A space created or dropped this instant has no committed FTS table: nothing to find there.
        if (find_space(space->id) == space && std::string(e.what()).find("no such table") == std::string::npos) {
          log::warn("BM25 query on space {} failed ({}): dense results only", space->id, e.what());
          ++dense_only_;
          degraded = true;
        }
      }
    }
    if (want_dense && want_bm25 && !have_dense) ++bm25_only_;
    if (cands.empty()) return {};
    if (config_.fusion == "linear" && want_dense && want_bm25) {
      // Convex combination of min-max normalised scores; a list a candidate is missing from gives 0.
      double bmin = 1e300, bmax = -1e300, dmin = 1e300, dmax = -1e300;
      for (const auto& [id, c] : cands) {
        if (c.bm25_rank) bmin = std::min(bmin, c.bm25_score), bmax = std::max(bmax, c.bm25_score);
        if (c.dense_rank) dmin = std::min(dmin, static_cast<double>(c.dense_score)), dmax = std::max(dmax, static_cast<double>(c.dense_score));
      }
      const double a = config_.linear_dense_weight;
      for (auto& [id, c] : cands) {
        const double b = c.bm25_rank ? (bmax > bmin ? (c.bm25_score - bmin) / (bmax - bmin) : 1.0) : 0.0;
        const double d = c.dense_rank ? (dmax > dmin ? (c.dense_score - dmin) / (dmax - dmin) : 1.0) : 0.0;
        c.fused = (1.0 - a) * b + a * d;
      }
    }
    std::vector<Passage> passages;
    passages.reserve(cands.size());
    // The WHERE clause is the isolation guarantee: only rows of this space, and of this user.
    auto st = db.prepare(
        "SELECT kind, text, source_doc, session_id, turn_ids, first_stamp, last_stamp, importance, last_accessed "
        "FROM memories WHERE memory_id=? AND space_no=? AND user_id=?");
    std::unordered_map<std::int64_t, std::pair<double, std::int64_t>> extras;  // importance, last_accessed
    for (const auto& [id, c] : cands) {
      st.bind(1, id).bind(2, space->no).bind(3, space->user_id);
      if (st.step()) {
        Passage p;
        p.memory_id = id;
        p.kind = space->kind;
        p.text = st.column_text(1);
        p.source = space->kind == MemoryKind::kKnowledge ? st.column_text(2) : st.column_text(3);
        p.session_id = st.column_text(3);
        p.user_id = space->user_id;
        p.turn_ids = parse_id_list(st.column_text(4));
        p.first_stamp_ns = st.column_int(5);
        p.last_stamp_ns = st.column_int(6);
        p.score = c.fused;
        p.dense_rank = c.dense_rank;
        p.dense_score = c.dense_score;
        p.bm25_rank = c.bm25_rank;
        extras[id] = {st.column_double(7), st.column_int(8)};
        passages.push_back(std::move(p));
      }
      st.reset();
    }
    auto order = [](const Passage& a, const Passage& b) {
      if (a.score != b.score) return a.score > b.score;
      if (a.dense_score != b.dense_score) return a.dense_score > b.dense_score;
      if (a.last_stamp_ns != b.last_stamp_ns) return a.last_stamp_ns > b.last_stamp_ns;
      return a.memory_id < b.memory_id;
    };
    std::sort(passages.begin(), passages.end(), order);
    if (req.recency_rerank && !passages.empty()) {
      // Generative Agents: alpha*relevance + beta*recency + gamma*importance, each min-max normalised.
      const double now = static_cast<double>(clock_->now());
      std::vector<double> rel, rec, imp;
      for (const auto& p : passages) {
        rel.push_back(p.score);
        const double hours = std::max(0.0, (now - static_cast<double>(extras[p.memory_id].second)) / 3.6e12);
        rec.push_back(std::pow(config_.recency_decay_per_hour, hours));
        imp.push_back(extras[p.memory_id].first);
      }
      auto normalise = [](std::vector<double>& v) {
        const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
        const double a = *lo, span = *hi - *lo;
        for (double& x : v) x = span > 0 ? (x - a) / span : 0.0;
      };
      normalise(rel), normalise(rec), normalise(imp);
      for (std::size_t i = 0; i < passages.size(); ++i)
        passages[i].score = config_.rerank_relevance_weight * rel[i] + config_.rerank_recency_weight * rec[i] +
                            config_.rerank_importance_weight * imp[i];
      std::sort(passages.begin(), passages.end(), order);
    }
    if (passages.size() > static_cast<std::size_t>(k)) passages.resize(k);
    return passages;
  }
};

// ---------------------------------------------------------------------------------------------

MemoryStore::MemoryStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

MemoryStore::~MemoryStore() {
  if (auto st = close(); !st) log::warn("closing the memory store: {}", st.error().message);
}

Result<std::unique_ptr<MemoryStore>> MemoryStore::open(const MemoryConfig& config, std::unique_ptr<Embedder> embedder,
                                                       const Clock* wall_clock) {
  if (!embedder) {
    if (config.embedder == "openai") {
      auto made = make_openai_embedder(config.openai);
      if (!made) return made.error();
      embedder = std::move(*made);
    } else {
      embedder = make_hashed_embedder(config.hashed);
    }
  }
  auto impl = std::make_unique<Impl>(config, std::move(embedder), wall_clock);
  if (auto st = impl->open(); !st) return st.error();
  log::info("memory store open: {} ({} spaces, embedder {})", impl->db_path_.string(), impl->spaces_.size(),
            impl->embedder_->id());
  return std::unique_ptr<MemoryStore>(new MemoryStore(std::move(impl)));
}

void MemoryStore::set_event_listener(std::function<void(const MemoryEvent&)> listener) {
  std::lock_guard lock(impl_->write_mu_);
  impl_->listener_ = std::move(listener);
}

const Embedder& MemoryStore::embedder() const { return *impl_->embedder_; }
const MemoryConfig& MemoryStore::config() const { return impl_->config_; }
std::filesystem::path MemoryStore::index_dir() const { return impl_->index_dir_; }

Result<AppendResult> MemoryStore::append_turns(const std::vector<TurnInput>& turns) {
  auto& im = *impl_;
  for (const auto& t : turns) {
    if (t.turn_id.empty() || t.user_id.empty() || t.session_id.empty())
      return make_error(ErrorCode::kInvalidArgument, "a turn needs turn_id, user_id and session_id");
    if (t.role != "user" && t.role != "assistant")
      return make_error(ErrorCode::kInvalidArgument, "turn " + t.turn_id + ": role must be user or assistant, not '" + t.role + "'");
    if (auto valid = decode_utf8(t.text); !valid)
      return make_error(ErrorCode::kInvalidArgument, "turn " + t.turn_id + ": " + valid.error().message);
  }
  std::lock_guard lock(im.write_mu_);
  if (im.closed_) return make_error(ErrorCode::kUnavailable, "the memory store is closed");
  AppendResult result;
  std::vector<std::shared_ptr<Space>> created;
  std::vector<PendingMemory> pending;
  try {
    SqliteTransaction tx(*im.writer_);
    auto exists = im.writer_->prepare("SELECT 1 FROM turns WHERE turn_id=?");
    auto insert = im.writer_->prepare(
        "INSERT INTO turns(turn_id, user_id, session_id, seq, role, speaker, text, stamp, received_at) VALUES(?,?,?,?,?,?,?,?,?)");
    for (const auto& t : turns) {
      exists.bind(1, t.turn_id);
      const bool known = exists.step();
      exists.reset();
      if (known) {
        ++result.duplicates;
        if (t.session_end) result.segments_created += im.end_session_in_tx(t.user_id, t.session_id, created, pending);
        continue;
      }
      auto space = im.get_or_create_space(user_space_id(t.user_id), MemoryKind::kEpisodic, t.user_id, created);
      result.segments_created += im.end_superseded_sessions_in_tx(t.user_id, t.session_id, t.stamp_ns, created, pending);
      Impl::SessionRow row = im.read_session(t.user_id, t.session_id);
      if (!row.exists) row.started = t.stamp_ns;
      row.exists = true;
      row.closed = false;  // a turn in a closed session reopens it; windows continue from where they were
      row.last = std::max(row.last, t.stamp_ns);
      const std::string speaker = !t.speaker.empty() ? t.speaker : t.role == "user" ? t.user_id : im.config_.robot_name;
      insert.bind(1, t.turn_id).bind(2, t.user_id).bind(3, t.session_id).bind(4, row.window.message_count);
      insert.bind(5, t.role).bind(6, speaker).bind(7, t.text).bind(8, t.stamp_ns).bind(9, im.clock_->now());
      insert.run();
      ++result.accepted;
      if (auto range = im.windower_.on_message(row.window)) {
        pending.push_back({space, im.create_segment(*space, t.user_id, t.session_id, row.started, *range), {}, "episode"});
        ++result.segments_created;
      }
      im.write_session(t.user_id, t.session_id, row);
      if (t.session_end) result.segments_created += im.end_session_in_tx(t.user_id, t.session_id, created, pending);
    }
    tx.commit();
  } catch (const SqliteError& e) {
    return make_error(ErrorCode::kIo, std::string("append_turns: ") + e.what());
  }
  im.publish_spaces(created);
  std::vector<MemoryEvent> events;
  try {
    im.embed_and_index(pending);
  } catch (const SqliteError& e) {
    log::warn("storing vectors failed ({}); they are rebuilt at the next start", e.what());
  }
  for (const auto& p : pending) {
    result.segment_ids.push_back(p.memory_id);
    events.push_back({p.space->user_id, "segment", p.memory_id, im.clock_->now()});
  }
  im.notify(events);
  return result;
}

Result<int> MemoryStore::end_session(const std::string& user_id, const std::string& session_id) {
  auto& im = *impl_;
  std::lock_guard lock(im.write_mu_);
  if (im.closed_) return make_error(ErrorCode::kUnavailable, "the memory store is closed");
  std::vector<std::shared_ptr<Space>> created;
  std::vector<PendingMemory> pending;
  int segments = 0;
  try {
    SqliteTransaction tx(*im.writer_);
    segments = im.end_session_in_tx(user_id, session_id, created, pending);
    tx.commit();
    im.publish_spaces(created);
    im.embed_and_index(pending);
  } catch (const SqliteError& e) {
    return make_error(ErrorCode::kIo, std::string("end_session: ") + e.what());
  }
  std::vector<MemoryEvent> events;
  for (const auto& p : pending) events.push_back({user_id, "segment", p.memory_id, im.clock_->now()});
  im.notify(events);
  return segments;
}

Result<int> MemoryStore::close_idle_sessions() {
  auto& im = *impl_;
  std::vector<std::pair<std::string, std::string>> idle;
  {
    std::lock_guard lock(im.write_mu_);
    if (im.closed_) return 0;
    try {
      auto st = im.writer_->prepare("SELECT user_id, session_id FROM sessions WHERE closed=0 AND last_stamp<?");
      st.bind(1, static_cast<std::int64_t>(im.clock_->now() - im.config_.session_idle_s * 1000000000LL));
      while (st.step()) idle.emplace_back(st.column_text(0), st.column_text(1));
    } catch (const SqliteError& e) {
      return make_error(ErrorCode::kIo, e.what());
    }
  }
  int segments = 0;
  for (const auto& [user, session] : idle) {
    auto r = end_session(user, session);
    if (!r) return r.error();
    segments += *r;
  }
  return segments;
}

Result<IngestResult> MemoryStore::ingest_document(const DocumentInput& document) {
  auto& im = *impl_;
  if (document.name.empty()) return make_error(ErrorCode::kInvalidArgument, "a document needs a name");
  auto chunks = im.splitter_->split(document.text);
  if (!chunks) return make_error(ErrorCode::kInvalidArgument, "document " + document.name + ": " + chunks.error().message);
  const std::string digest = sha256_hex(document.text);
  std::lock_guard lock(im.write_mu_);
  if (im.closed_) return make_error(ErrorCode::kUnavailable, "the memory store is closed");
  IngestResult result;
  std::vector<std::shared_ptr<Space>> created;
  std::vector<PendingMemory> pending;
  std::vector<std::int64_t> removed;
  std::shared_ptr<Space> space;
  try {
    {
      auto st = im.writer_->prepare("SELECT sha256 FROM documents WHERE name=?");
      st.bind(1, document.name);
      if (st.step() && st.column_text(0) == digest) {
        result.unchanged = 1;
        return result;
      }
    }
    SqliteTransaction tx(*im.writer_);
    space = im.get_or_create_space(kKnowledgeSpace, MemoryKind::kKnowledge, "", created);
    {
      auto st = im.writer_->prepare("SELECT memory_id FROM memories WHERE space_no=? AND source_doc=?");
      st.bind(1, space->no).bind(2, document.name);
      while (st.step()) removed.push_back(st.column_int(0));
    }
    auto del_fts = im.writer_->prepare("DELETE FROM " + fts_table(space->no) + " WHERE rowid=?");
    auto del_vec = im.writer_->prepare("DELETE FROM vectors WHERE memory_id=?");
    for (auto id : removed) {
      del_fts.bind(1, id);
      del_fts.run();
      del_vec.bind(1, id);
      del_vec.run();
    }
    im.writer_->prepare("DELETE FROM memories WHERE space_no=? AND source_doc=?").bind(1, space->no).bind(2, document.name).run();
    const std::int64_t now = im.clock_->now();
    for (const auto& c : *chunks) {
      const auto id = im.insert_memory(*space, "chunk", c.text, document.name, static_cast<std::int64_t>(c.start_index), "",
                                       "[]", now, now);
      pending.push_back({space, id, c.text, "chunk"});
    }
    im.writer_->prepare("INSERT OR REPLACE INTO documents(name, sha256, mime_type, chunk_count, ingested_at) VALUES(?,?,?,?,?)")
        .bind(1, document.name)
        .bind(2, digest)
        .bind(3, document.mime_type)
        .bind(4, static_cast<std::int64_t>(chunks->size()))
        .bind(5, now)
        .run();
    tx.commit();
    im.publish_spaces(created);
    for (auto id : removed) {
      if (space->index->remove(static_cast<std::uint64_t>(id))) ++space->changes;
    }
    im.embed_and_index(pending);
  } catch (const SqliteError& e) {
    return make_error(ErrorCode::kIo, "ingesting " + document.name + ": " + e.what());
  }
  result.documents = 1;
  result.chunks = static_cast<int>(pending.size());
  return result;
}

Result<std::int64_t> MemoryStore::add_user_memory(const std::string& user_id, const std::string& text,
                                                  std::int64_t stamp_ns, const std::string& kind) {
  auto ids = add_user_memories(user_id, {text}, stamp_ns);
  if (!ids) return ids.error();
  (void)kind;
  return ids->front();
}

Result<std::vector<std::int64_t>> MemoryStore::add_user_memories(const std::string& user_id,
                                                                 const std::vector<std::string>& texts,
                                                                 std::int64_t stamp_ns, const std::vector<Vector>* vectors) {
  auto& im = *impl_;
  if (user_id.empty()) return make_error(ErrorCode::kInvalidArgument, "user_id is empty");
  if (vectors && vectors->size() != texts.size())
    return make_error(ErrorCode::kInvalidArgument, "one vector per text is needed");
  if (vectors) {
    for (const auto& v : *vectors)
      if (static_cast<int>(v.size()) != im.embedder_->dim())
        return make_error(ErrorCode::kInvalidArgument, "vector of dimension " + std::to_string(v.size()) +
                                                           " for embedder dimension " + std::to_string(im.embedder_->dim()));
  }
  std::lock_guard lock(im.write_mu_);
  if (im.closed_) return make_error(ErrorCode::kUnavailable, "the memory store is closed");
  std::vector<std::shared_ptr<Space>> created;
  std::vector<PendingMemory> pending;
  std::vector<std::int64_t> ids;
  try {
    SqliteTransaction tx(*im.writer_);
    auto space = im.get_or_create_space(user_space_id(user_id), MemoryKind::kEpisodic, user_id, created);
    for (const auto& text : texts) {
      const auto id = im.insert_memory(*space, "fact", text, "", 0, "", "[]", stamp_ns, stamp_ns);
      ids.push_back(id);
      pending.push_back({space, id, text, "fact"});
    }
    tx.commit();
    im.publish_spaces(created);
    im.embed_and_index(pending, vectors);
  } catch (const SqliteError& e) {
    return make_error(ErrorCode::kIo, std::string("add_user_memories: ") + e.what());
  }
  return ids;
}

Result<RetrieveResult> MemoryStore::retrieve(const RetrieveRequest& request) {
  auto& im = *impl_;
  const int k = request.k > 0 ? request.k : im.config_.k;
  RetrieveResult result;
  Vector embedded;
  const Vector* qvec = request.query_vector;
  if (!qvec && request.mode != RetrievalMode::kBm25 && !request.query.empty()) {
    auto e = im.embedder_->embed({request.query});
    if (e) {
      embedded = std::move(e->front());
      qvec = &embedded;
    } else {
      ++im.embed_failures_;
      log::warn("query embedding failed ({}): BM25 only", e.error().message);
      result.degraded = true;
    }
  }
  const auto tokens = content_tokens(request.query);
  try {
    Impl::ReaderLease lease(im);
    if (request.knowledge) {
      if (auto space = im.find_space(kKnowledgeSpace))
        result.knowledge = im.search_space(lease.db(), space, request, qvec, tokens, k, result.degraded);
    }
    if (request.episodic && !request.user_id.empty()) {
      if (auto space = im.find_space(user_space_id(request.user_id))) {
        result.episodic = im.search_space(lease.db(), space, request, qvec, tokens, k, result.degraded);
      }
    }
  } catch (const SqliteError& e) {
    return make_error(ErrorCode::kIo, std::string("retrieve: ") + e.what());
  }
  if (im.config_.track_access && (!result.knowledge.empty() || !result.episodic.empty())) {
    std::lock_guard lock(im.write_mu_);
    if (!im.closed_) {
      try {
        SqliteTransaction tx(*im.writer_);
        auto st = im.writer_->prepare("UPDATE memories SET last_accessed=? WHERE memory_id=?");
        const auto now = im.clock_->now();
        for (const auto* list : {&result.knowledge, &result.episodic})
          for (const auto& p : *list) {
            st.bind(1, now).bind(2, p.memory_id);
            st.run();
          }
        tx.commit();
      } catch (const SqliteError& e) {
        log::warn("updating last_accessed failed: {}", e.what());
      }
    }
  }
  return result;
}

Result<ListResult> MemoryStore::list_memories(const std::string& user_id, int limit, int offset) {
  auto& im = *impl_;
  ListResult result;
  try {
    Impl::ReaderLease lease(im);
    auto& db = lease.db();
    auto count = db.prepare("SELECT count(*) FROM memories WHERE user_id=? AND user_id<>''");
    count.bind(1, user_id);
    result.total = count.step() ? static_cast<int>(count.column_int(0)) : 0;
    auto st = db.prepare(
        "SELECT memory_id, session_id, kind, text, first_stamp, last_stamp, turn_ids FROM memories "
        "WHERE user_id=? AND user_id<>'' ORDER BY first_stamp, memory_id LIMIT ? OFFSET ?");
    st.bind(1, user_id).bind(2, limit > 0 ? limit : 100).bind(3, std::max(0, offset));
    while (st.step()) {
      SegmentInfo s;
      s.memory_id = st.column_int(0);
      s.user_id = user_id;
      s.session_id = st.column_text(1);
      s.kind = st.column_text(2);
      s.text = st.column_text(3);
      s.first_stamp_ns = st.column_int(4);
      s.last_stamp_ns = st.column_int(5);
      s.turn_ids = parse_id_list(st.column_text(6));
      result.segments.push_back(std::move(s));
    }
  } catch (const SqliteError& e) {
    return make_error(ErrorCode::kIo, std::string("list_memories: ") + e.what());
  }
  return result;
}

Result<std::string> MemoryStore::export_user(const std::string& user_id, bool include_vectors) {
  auto& im = *impl_;
  nlohmann::json out;
  try {
    Impl::ReaderLease lease(im);
    auto& db = lease.db();
    out["user_id"] = user_id;
    out["exported_at_ns"] = im.clock_->now();
    out["embedder"] = im.embedder_->id();
    {
      auto st = db.prepare("SELECT created_at FROM users WHERE user_id=?");
      st.bind(1, user_id);
      out["known"] = st.step();
      if (out["known"].get<bool>()) out["created_at_ns"] = st.column_int(0);
    }
    auto& sessions = out["sessions"] = nlohmann::json::array();
    {
      auto st = db.prepare(
          "SELECT session_id, started_stamp, last_stamp, message_count, closed FROM sessions WHERE user_id=? ORDER BY started_stamp");
      st.bind(1, user_id);
      while (st.step())
        sessions.push_back({{"session_id", st.column_text(0)}, {"started_ns", st.column_int(1)}, {"last_ns", st.column_int(2)},
                            {"messages", st.column_int(3)}, {"closed", st.column_int(4) != 0}});
    }
    auto& turns = out["turns"] = nlohmann::json::array();
    {
      auto st = db.prepare(
          "SELECT turn_id, session_id, seq, role, speaker, text, stamp FROM turns WHERE user_id=? ORDER BY stamp, session_id, seq");
      st.bind(1, user_id);
      while (st.step())
        turns.push_back({{"turn_id", st.column_text(0)}, {"session_id", st.column_text(1)}, {"seq", st.column_int(2)},
                         {"role", st.column_text(3)}, {"speaker", st.column_text(4)}, {"text", st.column_text(5)},
                         {"stamp_ns", st.column_int(6)}});
    }
    auto& memories = out["memories"] = nlohmann::json::array();
    {
      auto st = db.prepare(
          "SELECT m.memory_id, m.kind, m.session_id, m.text, m.turn_ids, m.first_stamp, m.last_stamp, m.importance, "
          "m.created_at, m.last_accessed, v.embedder_id, v.dim, v.vec FROM memories m LEFT JOIN vectors v ON "
          "v.memory_id = m.memory_id WHERE m.user_id=? AND m.user_id<>'' ORDER BY m.memory_id");
      st.bind(1, user_id);
      while (st.step()) {
        nlohmann::json m = {{"memory_id", st.column_int(0)},      {"kind", st.column_text(1)},
                            {"session_id", st.column_text(2)},    {"text", st.column_text(3)},
                            {"turn_ids", parse_id_list(st.column_text(4))},
                            {"first_stamp_ns", st.column_int(5)}, {"last_stamp_ns", st.column_int(6)},
                            {"importance", st.column_double(7)},  {"created_at_ns", st.column_int(8)},
                            {"last_accessed_ns", st.column_int(9)}};
        if (!st.column_is_null(10)) {
          m["vector"] = {{"embedder_id", st.column_text(10)}, {"dim", st.column_int(11)}};
          if (include_vectors) m["vector"]["values"] = st.column_floats(12);
        }
        memories.push_back(std::move(m));
      }
    }
    auto space = im.find_space(user_space_id(user_id));
    out["index"] = space ? nlohmann::json{{"space_no", space->no}, {"vectors", space->index->size()},
                                          {"hnsw", space->index->uses_hnsw()}}
                         : nlohmann::json(nullptr);
  } catch (const SqliteError& e) {
    return make_error(ErrorCode::kIo, std::string("export_user: ") + e.what());
  }
  return out.dump(2);
}

Result<ForgetResult> MemoryStore::forget_user(const std::string& user_id) {
  auto& im = *impl_;
  if (user_id.empty()) return make_error(ErrorCode::kInvalidArgument, "user_id is empty");
  std::lock_guard lock(im.write_mu_);
  if (im.closed_) return make_error(ErrorCode::kUnavailable, "the memory store is closed");
  ForgetResult result;
  auto space = im.find_space(user_space_id(user_id));
  std::int64_t space_no = space ? space->no : -1;
  try {
    SqliteTransaction tx(*im.writer_);
    if (space_no < 0) {
      auto st = im.writer_->prepare("SELECT space_no FROM spaces WHERE space_id=?");
      st.bind(1, user_space_id(user_id));
      if (st.step()) space_no = st.column_int(0);
    }
    im.writer_->prepare("DELETE FROM turns WHERE user_id=?").bind(1, user_id).run();
    result.turns_deleted = im.writer_->changes();
    im.writer_->prepare("DELETE FROM sessions WHERE user_id=?").bind(1, user_id).run();
    im.writer_->prepare("DELETE FROM vectors WHERE memory_id IN (SELECT memory_id FROM memories WHERE user_id=? AND user_id<>'')")
        .bind(1, user_id)
        .run();
    if (space_no >= 0) {
      im.writer_->prepare("DELETE FROM vectors WHERE space_no=?").bind(1, space_no).run();
      im.writer_->prepare("DELETE FROM memories WHERE space_no=?").bind(1, space_no).run();
      result.segments_deleted += im.writer_->changes();
      im.writer_->exec("DROP TABLE IF EXISTS " + fts_table(space_no));
      im.writer_->prepare("DELETE FROM index_snapshots WHERE space_no=?").bind(1, space_no).run();
      im.writer_->prepare("DELETE FROM spaces WHERE space_no=?").bind(1, space_no).run();
    }
    im.writer_->prepare("DELETE FROM memories WHERE user_id=? AND user_id<>''").bind(1, user_id).run();
    result.segments_deleted += im.writer_->changes();
    im.writer_->prepare("DELETE FROM users WHERE user_id=?").bind(1, user_id).run();
    tx.commit();
  } catch (const SqliteError& e) {
    return make_error(ErrorCode::kIo, "forget_user " + user_id + ": " + e.what());
  }
  {
    std::unique_lock sl(im.spaces_mu_);
    im.spaces_.erase(user_space_id(user_id));
  }
  if (space_no >= 0) {
    // Every generation and any temporary file of this space.
    const std::string prefix = "space_" + std::to_string(space_no) + ".";
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(im.index_dir_, ec)) {
      if (entry.path().filename().string().rfind(prefix, 0) == 0 && fs::remove(entry.path(), ec)) ++result.files_deleted;
    }
    (void)fsync_directory(im.index_dir_);
  }
  try {
    im.writer_->exec("PRAGMA wal_checkpoint(TRUNCATE)");
  } catch (const SqliteError& e) {
    log::warn("checkpoint after forgetting a user: {}", e.what());
  }
  log::info("forgot user {}: {} turns, {} memories, {} index files", user_id, result.turns_deleted,
            result.segments_deleted, result.files_deleted);
  im.notify({{user_id, "forget", 0, im.clock_->now()}});
  return result;
}

Result<StoreStats> MemoryStore::stats() {
  auto& im = *impl_;
  StoreStats s;
  try {
    Impl::ReaderLease lease(im);
    auto& db = lease.db();
    s.users = static_cast<int>(db.scalar_int("SELECT count(*) FROM users"));
    s.sessions = static_cast<int>(db.scalar_int("SELECT count(*) FROM sessions"));
    s.turns = static_cast<int>(db.scalar_int("SELECT count(*) FROM turns"));
    s.segments = static_cast<int>(db.scalar_int("SELECT count(*) FROM memories WHERE kind<>'chunk'"));
    s.knowledge_chunks = static_cast<int>(db.scalar_int("SELECT count(*) FROM memories WHERE kind='chunk'"));
    s.documents = static_cast<int>(db.scalar_int("SELECT count(*) FROM documents"));
    s.database_bytes = db.scalar_int("PRAGMA page_count") * db.scalar_int("PRAGMA page_size");
  } catch (const SqliteError& e) {
    return make_error(ErrorCode::kIo, std::string("stats: ") + e.what());
  }
  s.embedder = im.embedder_->id();
  s.dimension = im.embedder_->dim();
  {
    std::shared_lock lock(im.spaces_mu_);
    s.spaces = static_cast<int>(im.spaces_.size());
    for (const auto& [id, space] : im.spaces_) {
      s.index_bytes += static_cast<std::int64_t>(space->index->memory_bytes());
      s.hnsw_spaces += space->index->uses_hnsw() ? 1 : 0;
    }
  }
  s.index_rebuilds = im.index_rebuilds_;
  s.index_repairs = im.index_repairs_;
  s.bm25_only_queries = im.bm25_only_;
  s.dense_only_queries = im.dense_only_;
  s.embed_failures = im.embed_failures_;
  return s;
}

Result<std::vector<std::string>> MemoryStore::user_ids() {
  auto& im = *impl_;
  std::vector<std::string> ids;
  try {
    Impl::ReaderLease lease(im);
    auto st = lease.db().prepare("SELECT user_id FROM users ORDER BY user_id");
    while (st.step()) ids.push_back(st.column_text(0));
  } catch (const SqliteError& e) {
    return make_error(ErrorCode::kIo, e.what());
  }
  return ids;
}

Result<UserFootprint> MemoryStore::user_footprint(const std::string& user_id) {
  auto& im = *impl_;
  UserFootprint f;
  try {
    Impl::ReaderLease lease(im);
    auto& db = lease.db();
    auto count = [&](const std::string& sql, bool bind_user = true) {
      auto st = db.prepare(sql);
      if (bind_user) st.bind(1, user_id);
      return st.step() ? st.column_int(0) : 0;
    };
    f.user_rows = count("SELECT count(*) FROM users WHERE user_id=?");
    f.session_rows = count("SELECT count(*) FROM sessions WHERE user_id=?");
    f.turn_rows = count("SELECT count(*) FROM turns WHERE user_id=?");
    f.memory_rows = count("SELECT count(*) FROM memories WHERE user_id=? AND user_id<>''");
    f.space_rows = count("SELECT count(*) FROM spaces WHERE user_id=? AND user_id<>''");
    // Orphans count against the user too: a vector, FTS table, snapshot row or file with no space.
    f.vector_rows = count("SELECT count(*) FROM vectors v JOIN spaces s ON s.space_no=v.space_no WHERE s.user_id=? AND s.user_id<>''") +
                    count("SELECT count(*) FROM vectors WHERE space_no NOT IN (SELECT space_no FROM spaces)", false);
    f.snapshot_rows = count("SELECT count(*) FROM index_snapshots WHERE space_no NOT IN (SELECT space_no FROM spaces)", false) +
                      count("SELECT count(*) FROM index_snapshots i JOIN spaces s ON s.space_no=i.space_no WHERE s.user_id=? AND s.user_id<>''");
    std::set<std::int64_t> live_spaces, user_spaces;
    {
      auto st = db.prepare("SELECT space_no, user_id FROM spaces");
      while (st.step()) {
        live_spaces.insert(st.column_int(0));
        if (st.column_text(1) == user_id) user_spaces.insert(st.column_int(0));
      }
    }
    {
      auto st = db.prepare("SELECT name FROM sqlite_master WHERE type='table' AND name GLOB 'fts_[0-9]*' AND name NOT GLOB '*_*_*'");
      while (st.step()) {
        const auto no = std::stoll(st.column_text(0).substr(4));
        if (!live_spaces.count(no) || user_spaces.count(no)) ++f.fts_tables;
      }
    }
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(im.index_dir_, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("space_", 0) != 0) continue;
      const auto no = std::stoll(name.substr(6));
      if (!live_spaces.count(no) || user_spaces.count(no)) ++f.index_files;
    }
  } catch (const SqliteError& e) {
    return make_error(ErrorCode::kIo, e.what());
  }
  if (auto space = im.find_space(user_space_id(user_id))) f.loaded_index_entries = 1 + static_cast<std::int64_t>(space->index->size());
  return f;
}

Result<std::vector<std::string>> MemoryStore::check_consistency() {
  auto& im = *impl_;
  std::lock_guard lock(im.write_mu_);  // a quiet moment: no writer between the counts
  std::vector<std::string> problems;
  std::vector<std::shared_ptr<Space>> spaces;
  {
    std::shared_lock sl(im.spaces_mu_);
    for (auto& [id, s] : im.spaces_) spaces.push_back(s);
  }
  try {
    for (const auto& s : spaces) {
      auto count = [&](const std::string& sql) {
        auto st = im.writer_->prepare(sql);
        st.bind(1, s->no);
        return st.step() ? st.column_int(0) : -1;
      };
      const auto memories = count("SELECT count(*) FROM memories WHERE space_no=?");
      const auto vectors = count("SELECT count(*) FROM vectors WHERE space_no=?");
      const auto fts = im.writer_->scalar_int("SELECT count(*) FROM " + fts_table(s->no));
      const auto indexed = static_cast<std::int64_t>(s->index->size());
      if (memories != vectors) problems.push_back(s->id + ": " + std::to_string(memories) + " memories, " + std::to_string(vectors) + " vectors");
      if (memories != fts) problems.push_back(s->id + ": " + std::to_string(memories) + " memories, " + std::to_string(fts) + " FTS rows");
      if (s->dense_ready && vectors != indexed)
        problems.push_back(s->id + ": " + std::to_string(vectors) + " vectors, " + std::to_string(indexed) + " in the index");
      std::set<std::uint64_t> labels;
      for (auto l : s->index->labels()) labels.insert(l);
      auto st = im.writer_->prepare("SELECT memory_id FROM vectors WHERE space_no=?");
      st.bind(1, s->no);
      while (st.step())
        if (s->dense_ready && !labels.count(static_cast<std::uint64_t>(st.column_int(0))))
          problems.push_back(s->id + ": memory " + std::to_string(st.column_int(0)) + " is not in the index");
    }
    const auto orphan_turn_sessions = im.writer_->scalar_int(
        "SELECT count(*) FROM turns t LEFT JOIN sessions s ON s.user_id=t.user_id AND s.session_id=t.session_id WHERE s.user_id IS NULL");
    if (orphan_turn_sessions) problems.push_back(std::to_string(orphan_turn_sessions) + " turns without a session row");
  } catch (const SqliteError& e) {
    return make_error(ErrorCode::kIo, e.what());
  }
  return problems;
}

Result<std::pair<std::vector<std::int64_t>, std::vector<std::int64_t>>> MemoryStore::search_user_vectors(
    const std::string& user_id, const std::vector<float>& query, int k) {
  auto space = impl_->find_space(user_space_id(user_id));
  if (!space) return make_error(ErrorCode::kNotFound, "no space for user " + user_id);
  if (static_cast<int>(query.size()) != space->dim) return make_error(ErrorCode::kInvalidArgument, "query dimension");
  std::pair<std::vector<std::int64_t>, std::vector<std::int64_t>> out;
  for (const auto& h : space->index->search(query.data(), k)) out.first.push_back(static_cast<std::int64_t>(h.label));
  for (const auto& h : space->index->exact_search(query.data(), k)) out.second.push_back(static_cast<std::int64_t>(h.label));
  return out;
}

Status MemoryStore::snapshot_all() {
  auto& im = *impl_;
  std::lock_guard lock(im.write_mu_);
  if (im.closed_) return {};
  std::vector<std::shared_ptr<Space>> spaces;
  {
    std::shared_lock sl(im.spaces_mu_);
    for (auto& [id, s] : im.spaces_) spaces.push_back(s);
  }
  for (auto& s : spaces) {
    if (s->changes > 0 && s->dense_ready) {
      if (auto st = im.snapshot_space(*s); !st) return st;
    }
  }
  return {};
}

Status MemoryStore::close() {
  auto& im = *impl_;
  if (im.config_.flush_sessions_on_close) {
    std::vector<std::pair<std::string, std::string>> open_sessions;
    {
      std::lock_guard lock(im.write_mu_);
      if (im.closed_) return {};
      try {
        auto st = im.writer_->prepare("SELECT user_id, session_id FROM sessions WHERE closed=0");
        while (st.step()) open_sessions.emplace_back(st.column_text(0), st.column_text(1));
      } catch (const SqliteError& e) {
        log::warn("listing open sessions at close: {}", e.what());
      }
    }
    for (const auto& [user, session] : open_sessions) {
      if (auto r = end_session(user, session); !r) log::warn("closing session {}: {}", session, r.error().message);
    }
  }
  Status snap = snapshot_all();
  std::lock_guard lock(im.write_mu_);
  if (im.closed_) return snap;
  im.closed_ = true;
  {
    std::lock_guard rl(im.readers_mu_);
    im.idle_readers_.clear();
  }
  try {
    if (im.writer_) im.writer_->exec("PRAGMA wal_checkpoint(TRUNCATE)");
  } catch (const SqliteError& e) {
    log::warn("final checkpoint: {}", e.what());
  }
  im.writer_.reset();
  return snap;
}

}  // namespace nadine::memory
