#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <thread>

#include "nadine/common/config.h"
#include "nadine/memory/memory_store.h"
#include "nadine/memory/text_splitter.h"
#include "nadine/memory/text_tokenizer.h"
#include "store_test_util.h"

using namespace nadine::memory;
using namespace nadine::memory::testing;
namespace fs = std::filesystem;

namespace {
std::unique_ptr<MemoryStore> open_store(const MemoryConfig& c, nadine::Clock* clock = nullptr) {
  auto s = MemoryStore::open(c, nullptr, clock);
  if (!s.ok()) FAIL(s.error().describe());
  return std::move(*s);
}

std::vector<TurnInput> conversation(const std::string& user, const std::string& session, int n,
                                    const std::string& topic, bool end) {
  std::vector<TurnInput> turns;
  for (int i = 0; i < n; ++i)
    turns.push_back(turn(user, session, i, "message " + std::to_string(i) + " about " + topic, end && i == n - 1));
  return turns;
}
}  // namespace

TEST_CASE("config: the memory section reads every key, checks ranges and rejects unknown keys", "[config]") {
  auto root = nadine::ConfigNode::load_file(std::string(NADINE_SOURCE_DIR) + "/services/memory-store/config.yaml", false);
  auto node = root.child("memory");
  const MemoryConfig c = read_memory_config(node);
  CHECK(c.k == 5);
  CHECK(c.chunk_size == 1000);
  CHECK(c.window_messages == 10);
  auto bad = nadine::ConfigNode::parse("memory:\n  k: 0\n");
  auto bad_node = bad.child("memory");
  CHECK_THROWS_AS(read_memory_config(bad_node), nadine::ConfigError);
  auto unknown = nadine::ConfigNode::parse("memory:\n  colour: blue\n");
  auto unknown_node = unknown.child("memory");
  CHECK_THROWS_WITH(read_memory_config(unknown_node), Catch::Contains("colour"));
}

TEST_CASE("append is idempotent by turn id and windows are built as turns arrive", "[store]") {
  auto store = open_store(test_config(fresh_dir("append_idempotent")));
  auto turns = conversation("mei", "s1", 12, "gardening", false);
  auto first = store->append_turns(turns);
  REQUIRE(first.ok());
  CHECK(first->accepted == 12);
  CHECK(first->segments_created == 1);  // [0,10)
  auto again = store->append_turns(turns);
  REQUIRE(again.ok());
  CHECK(again->accepted == 0);
  CHECK(again->duplicates == 12);
  CHECK(again->segments_created == 0);
  auto ended = store->end_session("mei", "s1");
  REQUIRE(ended.ok());
  CHECK(*ended == 1);  // tail [8,12)
  auto list = store->list_memories("mei");
  REQUIRE(list.ok());
  REQUIRE(list->segments.size() == 2);
  CHECK(list->segments[0].turn_ids.size() == 10);
  CHECK(list->segments[1].turn_ids == std::vector<std::string>{"mei/s1/8", "mei/s1/9", "mei/s1/10", "mei/s1/11"});
  CHECK(list->segments[0].text.rfind("[2023-05-08T13:56:00Z Monday 8 May 2023]\nmei: message 0 about gardening\nNadine: message 1", 0) == 0);
  auto problems = store->check_consistency();
  REQUIRE(problems.ok());
  CHECK(problems->empty());
}

TEST_CASE("windows never cross a session boundary", "[store]") {
  auto store = open_store(test_config(fresh_dir("session_boundary")));
  REQUIRE(store->append_turns(conversation("ana", "a", 6, "tea", true)).ok());
  REQUIRE(store->append_turns(conversation("ana", "b", 6, "coffee", true)).ok());
  auto list = store->list_memories("ana");
  REQUIRE(list->segments.size() == 2);
  for (const auto& s : list->segments) {
    for (const auto& id : s.turn_ids) CHECK(id.find("/" + s.session_id + "/") != std::string::npos);
  }
}

TEST_CASE("invalid turns are refused with a clear error", "[store]") {
  auto store = open_store(test_config(fresh_dir("invalid_turns")));
  auto t = turn("u", "s", 0, "hello");
  t.role = "narrator";
  auto r = store->append_turns({t});
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message.find("role") != std::string::npos);
  auto bad_utf8 = turn("u", "s", 1, std::string("caf\xc3"));
  CHECK_FALSE(store->append_turns({bad_utf8}).ok());
  CHECK(store->stats()->turns == 0);
}

TEST_CASE("second visit retrieves what was said in the first, across a restart", "[store]") {
  const auto dir = fresh_dir("second_visit");
  {
    auto store = open_store(test_config(dir));
    std::vector<TurnInput> turns = {
        turn("mei", "visit1", 0, "Hello Nadine, my daughter Lin just started violin lessons."),
        turn("mei", "visit1", 1, "How lovely! How is she finding the violin?"),
        turn("mei", "visit1", 2, "She practises every evening after school.", true)};
    REQUIRE(store->append_turns(turns).ok());
  }
  auto store = open_store(test_config(dir));
  RetrieveRequest req;
  req.user_id = "mei";
  req.query = "What instrument is Lin learning?";
  auto r = store->retrieve(req);
  REQUIRE(r.ok());
  REQUIRE(r->episodic.size() == 1);
  CHECK(r->episodic[0].text.find("violin") != std::string::npos);
  CHECK(r->episodic[0].lists() == "both");
  CHECK(r->episodic[0].turn_ids.size() == 3);
  CHECK(r->episodic[0].first_stamp_ns == kDay0);
  CHECK(store->stats()->index_rebuilds == 0);
}

TEST_CASE("isolation: over random users, a query never returns another user's memory", "[store][isolation]") {
  auto store = open_store(test_config(fresh_dir("isolation")));
  std::mt19937 rng(20240613);
  const std::vector<std::string> topics = {"violin", "garden", "football", "painting", "cooking", "hiking", "chess"};
  std::vector<std::string> users;
  for (int u = 0; u < 12; ++u) users.push_back("user" + std::to_string(u));
  for (const auto& u : users) {
    const int sessions = 1 + static_cast<int>(rng() % 3);
    for (int s = 0; s < sessions; ++s) {
      const int n = 2 + static_cast<int>(rng() % 15);
      // Everyone talks about the same topics, so only storage can keep them apart.
      REQUIRE(store->append_turns(conversation(u, "s" + std::to_string(s), n, topics[rng() % topics.size()], true)).ok());
    }
  }
  for (int q = 0; q < 200; ++q) {
    RetrieveRequest req;
    req.user_id = users[rng() % users.size()];
    req.query = "message about " + topics[rng() % topics.size()];
    req.k = 1 + static_cast<int>(rng() % 10);
    req.mode = static_cast<RetrievalMode>(rng() % 3);
    auto r = store->retrieve(req);
    REQUIRE(r.ok());
    CHECK_FALSE(r->episodic.empty());
    for (const auto& p : r->episodic) {
      CHECK(p.user_id == req.user_id);
      for (const auto& id : p.turn_ids) CHECK(id.rfind(req.user_id + "/", 0) == 0);
    }
  }
  RetrieveRequest nobody;
  nobody.user_id = "stranger";
  nobody.query = "violin";
  auto r = store->retrieve(nobody);
  REQUIRE(r.ok());
  CHECK(r->episodic.empty());
}

TEST_CASE("forget removes every row, FTS entry, vector and index file of the user and nobody else's", "[store][forget]") {
  const auto dir = fresh_dir("forget");
  auto store = open_store(test_config(dir));
  std::vector<MemoryEvent> events;
  store->set_event_listener([&](const MemoryEvent& e) { events.push_back(e); });
  REQUIRE(store->append_turns(conversation("zed", "s1", 30, "xylophonequest", true)).ok());
  REQUIRE(store->append_turns(conversation("amy", "s1", 12, "xylophonequest", true)).ok());
  REQUIRE(store->snapshot_all().ok());
  REQUIRE(store->ingest_document({"faq.md", "The robot Nadine lives in Geneva.\n\nIt speaks English."}).ok());
  auto before = store->user_footprint("zed");
  REQUIRE(before.ok());
  CHECK(before->turn_rows == 30);
  CHECK(before->index_files >= 1);
  CHECK(before->fts_tables == 1);

  auto forgot = store->forget_user("zed");
  REQUIRE(forgot.ok());
  CHECK(forgot->turns_deleted == 30);
  CHECK(forgot->segments_deleted == 4);
  REQUIRE_FALSE(events.empty());
  CHECK(events.back().kind == "forget");
  CHECK(events.back().user_id == "zed");

  auto after = store->user_footprint("zed");
  REQUIRE(after.ok());
  CHECK(after->total() == 0);
  // The unique word is nowhere in any FTS table any more, except amy's own.
  RetrieveRequest req;
  req.user_id = "zed";
  req.query = "xylophonequest";
  CHECK(store->retrieve(req)->episodic.empty());
  req.user_id = "amy";
  CHECK_FALSE(store->retrieve(req)->episodic.empty());
  auto exported = store->export_user("zed");
  REQUIRE(exported.ok());
  auto j = nlohmann::json::parse(*exported);
  CHECK(j["turns"].empty());
  CHECK(j["memories"].empty());
  CHECK(j["known"] == false);
  // Nothing comes back after a restart either.
  store.reset();
  auto reopened = open_store(test_config(dir));
  CHECK(reopened->user_footprint("zed")->total() == 0);
  CHECK(reopened->user_footprint("amy")->turn_rows == 12);
  CHECK(reopened->check_consistency()->empty());
}

TEST_CASE("export holds every turn, segment and vector kept about a person", "[store]") {
  auto store = open_store(test_config(fresh_dir("export")));
  REQUIRE(store->append_turns(conversation("bo", "s1", 11, "kites", true)).ok());
  auto exported = store->export_user("bo");
  REQUIRE(exported.ok());
  auto j = nlohmann::json::parse(*exported);
  CHECK(j["turns"].size() == 11);
  CHECK(j["memories"].size() == 2);
  CHECK(j["memories"][0]["vector"]["values"].size() == static_cast<std::size_t>(store->embedder().dim()));
  CHECK(j["sessions"][0]["closed"] == true);
}

TEST_CASE("knowledge: re-ingesting the same document is a no-op, a changed one replaces its chunks", "[store][knowledge]") {
  auto store = open_store(test_config(fresh_dir("knowledge")));
  std::string text;
  for (int i = 0; i < 30; ++i) text += "Paragraph " + std::to_string(i) + " describes the museum opening hours and tickets.\n\n";
  auto first = store->ingest_document({"hours.md", text});
  REQUIRE(first.ok());
  CHECK(first->documents == 1);
  auto splitter = TextSplitter::create({1000, 200});
  const auto expected_chunks = static_cast<int>(splitter->split(text)->size());
  CHECK(expected_chunks >= 2);
  CHECK(first->chunks == expected_chunks);
  auto same = store->ingest_document({"hours.md", text});
  REQUIRE(same.ok());
  CHECK(same->unchanged == 1);
  CHECK(store->stats()->knowledge_chunks == expected_chunks);
  auto changed = store->ingest_document({"hours.md", "The museum is closed on Mondays."});
  REQUIRE(changed.ok());
  CHECK(changed->chunks == 1);
  CHECK(store->stats()->knowledge_chunks == 1);
  RetrieveRequest req;
  req.query = "When is the museum closed?";
  auto r = store->retrieve(req);
  REQUIRE(r.ok());
  REQUIRE(r->knowledge.size() == 1);
  CHECK(r->knowledge[0].source == "hours.md");
  CHECK(r->episodic.empty());
  CHECK(store->check_consistency()->empty());
}

TEST_CASE("query syntax in user text never reaches FTS5 as syntax", "[store][bm25]") {
  auto store = open_store(test_config(fresh_dir("fts_escaping")));
  REQUIRE(store->append_turns(conversation("q", "s", 4, "robots AND \"dancing\" NOT (x*) -y: NEAR", true)).ok());
  for (const std::string query : {"\"", "AND OR NOT", "NEAR(", "a:b -c *", "\"robots\" AND", ")))((("}) {
    RetrieveRequest req;
    req.user_id = "q";
    req.query = query;
    req.mode = RetrievalMode::kBm25;
    auto r = store->retrieve(req);
    REQUIRE(r.ok());
    CHECK_FALSE(r->degraded);
  }
  CHECK(fts5_match_expression({"say\"hi", "and"}) == "\"and\" OR \"say\"\"hi\"");
}

TEST_CASE("small spaces are re-scored with the non-negative Lucene IDF", "[store][bm25]") {
  auto store = open_store(test_config(fresh_dir("small_bm25")));
  // Two one-turn sessions: FTS5's own IDF for "robot" (in 1 of 2 rows) is about zero.
  REQUIRE(store->append_turns({turn("r", "s1", 0, "the robot waved", true)}).ok());
  REQUIRE(store->append_turns({turn("r", "s2", 0, "the weather is grey", true)}).ok());
  RetrieveRequest req;
  req.user_id = "r";
  req.query = "robot";
  req.mode = RetrievalMode::kBm25;
  auto r = store->retrieve(req);
  REQUIRE(r.ok());
  REQUIRE(r->episodic.size() == 1);
  CHECK(r->episodic[0].text.find("robot waved") != std::string::npos);
}

TEST_CASE("fusion is deterministic: same store, same query, same order", "[store][rrf]") {
  auto store = open_store(test_config(fresh_dir("rrf_determinism")));
  for (int s = 0; s < 6; ++s) REQUIRE(store->append_turns(conversation("d", "s" + std::to_string(s), 7, "same words", true)).ok());
  RetrieveRequest req;
  req.user_id = "d";
  req.query = "message about same words";
  req.k = 6;
  auto a = store->retrieve(req);
  auto b = store->retrieve(req);
  REQUIRE(a->episodic.size() == 6);
  for (std::size_t i = 0; i < 6; ++i) CHECK(a->episodic[i].memory_id == b->episodic[i].memory_id);
}

TEST_CASE("recency re-rank lets a recently used memory overtake an equally relevant older one", "[store][rerank]") {
  nadine::ManualClock clock(kDay0);
  auto config = test_config(fresh_dir("recency"));
  config.track_access = false;         // the plain query below must not refresh both
  config.rerank_relevance_weight = 0.1;  // equal texts still get ranks 1 and 2 in RRF; make recency decide
  auto store = open_store(config, &clock);
  REQUIRE(store->append_turns(conversation("e", "old", 3, "identical topic", true)).ok());
  clock.advance(24LL * 3600 * 1'000'000'000LL);
  REQUIRE(store->append_turns(conversation("e", "new", 3, "identical topic", true)).ok());
  clock.advance(3600LL * 1'000'000'000LL);
  RetrieveRequest req;
  req.user_id = "e";
  req.query = "identical topic";
  auto plain = store->retrieve(req);
  REQUIRE(plain->episodic.size() == 2);
  CHECK(plain->episodic[0].session_id == "old");  // tie broken by the lower id without re-rank
  req.recency_rerank = true;
  auto r = store->retrieve(req);
  REQUIRE(r.ok());
  REQUIRE(r->episodic.size() == 2);
  CHECK(r->episodic[0].session_id == "new");
}

TEST_CASE("a corrupt index snapshot is rebuilt from SQLite with a warning and counted", "[store][recovery]") {
  const auto dir = fresh_dir("corrupt_index");
  {
    auto store = open_store(test_config(dir));
    REQUIRE(store->append_turns(conversation("c", "s", 40, "lighthouses", true)).ok());
  }
  std::vector<fs::path> files;
  for (auto& e : fs::directory_iterator(dir / "index")) files.push_back(e.path());
  REQUIRE(files.size() >= 1);
  for (auto& f : files) {
    std::fstream io(f, std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(40);
    io.write("garbage!", 8);
  }
  auto store = open_store(test_config(dir));
  auto stats = store->stats();
  REQUIRE(stats.ok());
  CHECK(stats->index_rebuilds == 1);
  CHECK(store->check_consistency()->empty());
  RetrieveRequest req;
  req.user_id = "c";
  req.query = "lighthouses";
  req.mode = RetrievalMode::kDense;
  CHECK(store->retrieve(req)->episodic.size() == 5);
}

TEST_CASE("a missing index file is rebuilt; a snapshot that is only behind is topped up", "[store][recovery]") {
  const auto dir = fresh_dir("missing_index");
  {
    auto store = open_store(test_config(dir));
    REQUIRE(store->append_turns(conversation("m", "s", 20, "kayaks", true)).ok());
  }
  for (auto& e : fs::directory_iterator(dir / "index")) fs::remove(e.path());
  {
    auto store = open_store(test_config(dir));
    CHECK(store->stats()->index_rebuilds == 1);
    CHECK(store->check_consistency()->empty());
  }
  auto store = open_store(test_config(dir));
  CHECK(store->stats()->index_rebuilds == 0);
}

TEST_CASE("a corrupt database is refused with a clear error and never overwritten", "[store][recovery]") {
  const auto dir = fresh_dir("corrupt_db");
  std::string garbage(64 * 1024, '\0');
  std::mt19937 rng(7);
  for (auto& c : garbage) c = static_cast<char>(rng());
  {
    std::ofstream out(dir / "memory.db", std::ios::binary);
    out << garbage;
  }
  auto r = MemoryStore::open(test_config(dir));
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message.find("not a usable memory-store database") != std::string::npos);
  CHECK(r.error().message.find("not modified") != std::string::npos);
  std::ifstream in(dir / "memory.db", std::ios::binary);
  std::string after((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(after == garbage);
}

TEST_CASE("a database with damaged pages fails the integrity check and is left as it is", "[store][recovery]") {
  const auto dir = fresh_dir("damaged_db");
  {
    auto store = open_store(test_config(dir));
    for (int s = 0; s < 20; ++s) REQUIRE(store->append_turns(conversation("p", "s" + std::to_string(s), 12, "pages", true)).ok());
  }
  const auto db = dir / "memory.db";
  const auto size = fs::file_size(db);
  REQUIRE(size > 8 * 4096);
  {
    std::fstream io(db, std::ios::in | std::ios::out | std::ios::binary);
    for (std::uint64_t page = 2; page * 4096 < size; page += 2) {
      io.seekp(static_cast<std::streamoff>(page * 4096 + 100));
      io.write("\xde\xad\xbe\xef\xde\xad\xbe\xef", 8);
    }
  }
  std::ifstream before_in(db, std::ios::binary);
  std::string before((std::istreambuf_iterator<char>(before_in)), std::istreambuf_iterator<char>());
  auto r = MemoryStore::open(test_config(dir));
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message.find("not a usable memory-store database") != std::string::npos);
  std::ifstream after_in(db, std::ios::binary);
  std::string after((std::istreambuf_iterator<char>(after_in)), std::istreambuf_iterator<char>());
  CHECK(after == before);
}

TEST_CASE("changing the embedder re-embeds every space, never mixes vectors", "[store][embedder]") {
  const auto dir = fresh_dir("embedder_change");
  std::string old_id;
  {
    auto store = open_store(test_config(dir));
    REQUIRE(store->append_turns(conversation("x", "s", 15, "origami", true)).ok());
    old_id = store->embedder().id();
  }
  auto config = test_config(dir);
  config.hashed.dim = 128;  // the default is 512
  auto store = open_store(config);
  CHECK(store->embedder().id() != old_id);
  auto exported = nlohmann::json::parse(*store->export_user("x"));
  for (const auto& m : exported["memories"]) {
    CHECK(m["vector"]["embedder_id"] == store->embedder().id());
    CHECK(m["vector"]["dim"] == 128);
  }
  CHECK(store->check_consistency()->empty());
  RetrieveRequest req;
  req.user_id = "x";
  req.query = "origami";
  req.mode = RetrievalMode::kDense;
  CHECK(store->retrieve(req)->episodic.size() == 2);
}

namespace {
// An embedder that can be switched off, to exercise the degraded modes.
class FlakyEmbedder final : public Embedder {
 public:
  FlakyEmbedder() : inner_(make_hashed_embedder()) {}
  const std::string& id() const override { return inner_->id(); }
  int dim() const override { return inner_->dim(); }
  nadine::Result<std::vector<Vector>> embed(const std::vector<std::string>& texts) const override {
    if (down) return nadine::make_error(nadine::ErrorCode::kUnavailable, "embedder switched off");
    return inner_->embed(texts);
  }
  std::atomic<bool> down{false};

 private:
  std::unique_ptr<Embedder> inner_;
};
}  // namespace

TEST_CASE("embedder down: BM25 only, counted; the missing vectors are filled in later", "[store][degraded]") {
  const auto dir = fresh_dir("embedder_down");
  {
    auto flaky = std::make_unique<FlakyEmbedder>();
    auto* handle = flaky.get();
    auto store = MemoryStore::open(test_config(dir), std::move(flaky));
    REQUIRE(store.ok());
    handle->down = true;
    REQUIRE((*store)->append_turns(conversation("f", "s", 12, "submarines", true)).ok());
    RetrieveRequest req;
    req.user_id = "f";
    req.query = "submarines";
    auto r = (*store)->retrieve(req);
    REQUIRE(r.ok());
    CHECK(r->degraded);
    CHECK(r->episodic.size() == 2);  // BM25 still answers
    CHECK((*store)->stats()->embed_failures >= 2);
    CHECK_FALSE((*store)->check_consistency()->empty());  // vectors missing, and reported
    handle->down = false;
  }
  auto store = open_store(test_config(dir));
  CHECK(store->check_consistency()->empty());
}

TEST_CASE("retrieve runs concurrently with ingestion (run under ThreadSanitizer too)", "[store][concurrency]") {
  auto config = test_config(fresh_dir("concurrent"));
  config.hnsw_threshold = 8;  // the spaces move from exact scan to HNSW while readers search them
  auto store = open_store(config);
  REQUIRE(store->ingest_document({"doc.txt", "Nadine is a social robot built in Singapore."}).ok());
  std::atomic<bool> done{false};
  std::atomic<int> failures{0}, foreign{0};
  std::atomic<long> queries{0};
  std::vector<std::thread> readers;
  for (int t = 0; t < 3; ++t) {
    readers.emplace_back([&, t] {
      int i = 0;
      while (!done) {
        RetrieveRequest req;
        req.user_id = "w" + std::to_string((t + i) % 4);
        req.query = "message about trains";
        auto r = store->retrieve(req);
        if (!r.ok()) {
          ++failures;
        } else {
          for (const auto& p : r->episodic)
            if (p.user_id != req.user_id) ++foreign;
        }
        if (t == 0 && !store->stats().ok()) ++failures;  // walks every space's index
        if (t == 1 && !store->list_memories(req.user_id).ok()) ++failures;
        ++queries;
        ++i;
      }
    });
  }
  for (int s = 0; s < 30; ++s) {
    const std::string user = "w" + std::to_string(s % 4);
    REQUIRE(store->append_turns(conversation(user, "s" + std::to_string(s), 13, "trains", true)).ok());
    if (s == 20) REQUIRE(store->forget_user("w3").ok());
  }
  done = true;
  for (auto& r : readers) r.join();
  CHECK(failures == 0);
  CHECK(foreign == 0);
  CHECK(queries > 0);
  CHECK(store->stats()->hnsw_spaces > 0);
  CHECK(store->check_consistency()->empty());
}

TEST_CASE("idle sessions are closed by the clock and their tail is kept", "[store]") {
  nadine::ManualClock clock(kDay0);
  auto config = test_config(fresh_dir("idle"));
  config.session_idle_s = 600;
  auto store = open_store(config, &clock);
  REQUIRE(store->append_turns(conversation("i", "s", 5, "boats", false)).ok());
  CHECK(*store->close_idle_sessions() == 0);
  clock.advance(700LL * 1'000'000'000LL);  // the last turn was at +4 s
  CHECK(*store->close_idle_sessions() == 1);
  CHECK(store->list_memories("i")->segments.size() == 1);
}

TEST_CASE("a turn of a new session closes the user's interrupted session at once", "[store]") {
  // The agent was killed mid-session: no session_end ever comes for "s1". The user's next session
  // must make s1's partial window recallable without waiting session_idle_s.
  nadine::ManualClock clock(kDay0);
  auto config = test_config(fresh_dir("superseded_session"));
  config.session_idle_s = 600;
  auto store = open_store(config, &clock);
  REQUIRE(store->append_turns(conversation("kim", "s1", 5, "volcanoes", false)).ok());
  REQUIRE(store->append_turns(conversation("lee", "t1", 3, "tulips", false)).ok());
  CHECK(store->list_memories("kim")->segments.empty());

  clock.advance(60LL * 1'000'000'000LL);  // far below the idle time
  TurnInput next = turn("kim", "s2", 0, "hello again, I am back");
  next.stamp_ns = clock.now();
  auto appended = store->append_turns({next});
  REQUIRE(appended.ok());
  CHECK(appended->accepted == 1);
  CHECK(appended->segments_created == 1);

  auto list = store->list_memories("kim");
  REQUIRE(list->segments.size() == 1);
  CHECK(list->segments[0].session_id == "s1");
  CHECK(list->segments[0].turn_ids.size() == 5);
  CHECK(list->segments[0].text.find("volcanoes") != std::string::npos);
  RetrieveRequest req;
  req.user_id = "kim";
  req.query = "volcanoes";
  auto found = store->retrieve(req);
  REQUIRE(found.ok());
  REQUIRE(found->episodic.size() == 1);
  CHECK(found->episodic[0].session_id == "s1");
  // Another user's open session is not touched, and the new session stays open.
  CHECK(store->list_memories("lee")->segments.empty());
  CHECK(*store->close_idle_sessions() == 0);
  CHECK(*store->end_session("kim", "s2") == 1);
}

TEST_CASE("a late turn of an older session does not close the newer session", "[store]") {
  nadine::ManualClock clock(kDay0 + 100LL * 1'000'000'000LL);
  auto config = test_config(fresh_dir("late_turn"));
  config.session_idle_s = 600;
  auto store = open_store(config, &clock);
  REQUIRE(store->append_turns(conversation("kim", "s1", 5, "volcanoes", false)).ok());  // stamps +0..+4 s
  std::vector<TurnInput> second;
  for (int i = 0; i < 3; ++i) {
    TurnInput t = turn("kim", "s2", i, "message about glaciers");
    t.stamp_ns = kDay0 + (50LL + i) * 1'000'000'000LL;
    second.push_back(t);
  }
  auto r2 = store->append_turns(second);
  REQUIRE(r2.ok());
  CHECK(r2->segments_created == 1);  // s1's tail
  // A turn of s1 delivered late (stamped before s2's turns) reopens s1 but leaves s2 open.
  TurnInput late = turn("kim", "s1", 5, "one more thing about volcanoes");
  late.stamp_ns = kDay0 + 5LL * 1'000'000'000LL;
  auto r3 = store->append_turns({late});
  REQUIRE(r3.ok());
  CHECK(r3->accepted == 1);
  CHECK(r3->segments_created == 0);
  CHECK(*store->end_session("kim", "s2") == 1);
}

TEST_CASE("shutdown flushes open sessions so no turn is left out of memory", "[store]") {
  const auto dir = fresh_dir("flush_on_close");
  {
    auto store = open_store(test_config(dir));
    REQUIRE(store->append_turns(conversation("g", "s", 3, "owls", false)).ok());
    CHECK(store->list_memories("g")->segments.empty());
  }
  auto store = open_store(test_config(dir));
  auto list = store->list_memories("g");
  REQUIRE(list->segments.size() == 1);
  CHECK(list->segments[0].turn_ids.size() == 3);
}
