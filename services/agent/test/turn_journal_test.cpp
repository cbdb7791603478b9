// The turn journal: what the agent published survives its death and is replayed at start.
#include "nadine/agent/turn_journal.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace nadine::agent;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(NADINE_BINARY_DIR) / "test-tmp" / "agent_journal" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TurnOut turn(int n, const std::string& user = "u-1") {
  TurnOut t;
  t.turn_id = "turn-" + std::to_string(n);
  t.user_id = user;
  t.session_id = "s-" + user;
  t.role = n % 2 ? "assistant" : "user";
  t.text = "line \"" + std::to_string(n) + "\" with unicode caf\xC3\xA9 and a\nnewline";
  t.stamp_unix_ns = 1'700'000'000'000'000'000LL + n * nadine::kNanosPerSecond;
  t.session_end = n % 7 == 6;
  return t;
}

std::vector<std::string> ids_of(const std::vector<TurnOut>& turns) {
  std::vector<std::string> ids;
  for (const auto& t : turns) ids.push_back(t.turn_id);
  return ids;
}

std::size_t lines_of(const fs::path& file) {
  std::ifstream in(file);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

TurnJournalOptions keep(std::size_t n) {
  TurnJournalOptions o;
  o.keep_turns = n;
  return o;
}

}  // namespace

TEST_CASE("journal: every appended turn is on disk and comes back whole after a crash") {
  const fs::path file = fresh_dir("reload") / "agent_turns.jsonl";
  {
    auto journal = TurnJournal::open(file.string(), keep(200)).value();
    for (int i = 0; i < 5; ++i) REQUIRE(journal->append(turn(i)).ok());
    CHECK(lines_of(file) == 5);
    // "Crash": the instance goes without any shutdown step the journal could rely on.
  }
  auto reopened = TurnJournal::open(file.string(), keep(200)).value();
  const auto replay = reopened->recent(0);
  REQUIRE(replay.size() == 5);
  for (int i = 0; i < 5; ++i) {
    const TurnOut expected = turn(i);
    CHECK(replay[i].turn_id == expected.turn_id);
    CHECK(replay[i].user_id == expected.user_id);
    CHECK(replay[i].session_id == expected.session_id);
    CHECK(replay[i].role == expected.role);
    CHECK(replay[i].text == expected.text);
    CHECK(replay[i].stamp_unix_ns == expected.stamp_unix_ns);
    CHECK(replay[i].session_end == expected.session_end);
  }
  CHECK(reopened->skipped_lines() == 0);
}

TEST_CASE("journal: the replay is the newest kept turns, oldest first") {
  const fs::path file = fresh_dir("newest") / "agent_turns.jsonl";
  {
    auto journal = TurnJournal::open(file.string(), keep(3)).value();
    for (int i = 0; i < 5; ++i) REQUIRE(journal->append(turn(i)).ok());
  }
  auto reopened = TurnJournal::open(file.string(), keep(3)).value();
  CHECK(ids_of(reopened->recent(0)) == std::vector<std::string>{"turn-2", "turn-3", "turn-4"});
}

TEST_CASE("journal: past twice the kept count the file is compacted to the newest turns") {
  const fs::path file = fresh_dir("compact") / "agent_turns.jsonl";
  auto journal = TurnJournal::open(file.string(), keep(4)).value();
  for (int i = 0; i < 8; ++i) REQUIRE(journal->append(turn(i)).ok());
  CHECK(lines_of(file) == 8);  // twice the kept count: not yet
  REQUIRE(journal->append(turn(8)).ok());
  CHECK(lines_of(file) == 4);
  CHECK(journal->lines_in_file() == 4);
  CHECK_FALSE(fs::exists(file.string() + ".tmp"));
  // Appends go on into the new file, not the replaced one.
  REQUIRE(journal->append(turn(9)).ok());
  CHECK(lines_of(file) == 5);
  auto reopened = TurnJournal::open(file.string(), keep(4)).value();
  CHECK(ids_of(reopened->recent(0)) == std::vector<std::string>{"turn-6", "turn-7", "turn-8", "turn-9"});
}

TEST_CASE("journal: a file grown past the limit under a larger keep is compacted at open") {
  const fs::path file = fresh_dir("compact_open") / "agent_turns.jsonl";
  {
    auto journal = TurnJournal::open(file.string(), keep(100)).value();
    for (int i = 0; i < 10; ++i) REQUIRE(journal->append(turn(i)).ok());
  }
  auto smaller = TurnJournal::open(file.string(), keep(2)).value();
  CHECK(lines_of(file) == 2);
  CHECK(ids_of(smaller->recent(0)) == std::vector<std::string>{"turn-8", "turn-9"});
}

TEST_CASE("journal: a corrupt line is skipped with a warning and the rest replays") {
  const fs::path file = fresh_dir("corrupt") / "agent_turns.jsonl";
  {
    std::ofstream out(file);
    out << turn_to_json_line(turn(0)) << "\n";
    out << "{\"turn_id\": \"broken\", \"user_id\": \n";       // not JSON
    out << "[1, 2, 3]\n";                                      // JSON, not a turn
    out << "{\"turn_id\": \"t\", \"user_id\": 5}\n";            // wrong types, missing fields
    out << turn_to_json_line(turn(1)) << "\n";
    out << turn_to_json_line(turn(2)).substr(0, 20);          // torn last write, no newline
  }
  auto journal = TurnJournal::open(file.string(), keep(200)).value();
  CHECK(journal->skipped_lines() == 4);
  CHECK(ids_of(journal->recent(0)) == std::vector<std::string>{"turn-0", "turn-1"});
  // The file was rewritten clean: the next turn is a line of its own, not glued to the torn one.
  REQUIRE(journal->append(turn(3)).ok());
  auto reopened = TurnJournal::open(file.string(), keep(200)).value();
  CHECK(reopened->skipped_lines() == 0);
  CHECK(ids_of(reopened->recent(0)) == std::vector<std::string>{"turn-0", "turn-1", "turn-3"});
}

TEST_CASE("journal: turns older than the age limit are not replayed") {
  const fs::path file = fresh_dir("age") / "agent_turns.jsonl";
  TurnJournalOptions options = keep(200);
  options.max_age_ns = 10 * nadine::kNanosPerSecond;
  auto journal = TurnJournal::open(file.string(), options).value();
  for (int i = 0; i < 30; ++i) REQUIRE(journal->append(turn(i)).ok());
  const nadine::Nanos now = turn(29).stamp_unix_ns;
  const auto replay = journal->recent(now);
  REQUIRE(replay.size() == 11);  // stamps 19..29 s
  CHECK(replay.front().turn_id == "turn-19");
}

TEST_CASE("journal: a forgotten person's turns leave the file at once") {
  const fs::path file = fresh_dir("forget") / "agent_turns.jsonl";
  auto journal = TurnJournal::open(file.string(), keep(200)).value();
  REQUIRE(journal->append(turn(0, "u-mei")).ok());
  REQUIRE(journal->append(turn(1, "u-tom")).ok());
  REQUIRE(journal->append(turn(2, "u-mei")).ok());
  REQUIRE(journal->forget("u-mei").ok());
  std::stringstream content;
  content << std::ifstream(file).rdbuf();
  CHECK(content.str().find("u-mei") == std::string::npos);
  auto reopened = TurnJournal::open(file.string(), keep(200)).value();
  CHECK(ids_of(reopened->recent(0)) == std::vector<std::string>{"turn-1"});
}

TEST_CASE("journal: an unusable path or a zero count is an error, not a crash") {
  const fs::path dir = fresh_dir("bad");
  CHECK_FALSE(TurnJournal::open((dir / "missing-folder" / "agent_turns.jsonl").string(), keep(10)).ok());
  CHECK_FALSE(TurnJournal::open(dir.string(), keep(10)).ok());  // a folder, not a file
  CHECK_FALSE(TurnJournal::open((dir / "agent_turns.jsonl").string(), keep(0)).ok());
}

TEST_CASE("journal: a batch is appended in order and replays like single appends") {
  const fs::path file = fresh_dir("batch") / "agent_turns.jsonl";
  {
    auto journal = TurnJournal::open(file.string(), keep(3)).value();
    REQUIRE(journal->append(turn(0)).ok());
    REQUIRE(journal->append(std::vector<TurnOut>{turn(1), turn(2), turn(3), turn(4), turn(5), turn(6)}).ok());
    CHECK(lines_of(file) == 3);  // 7 lines > twice 3: compacted right after the batch
    REQUIRE(journal->append(std::vector<TurnOut>{}).ok());
  }
  auto reopened = TurnJournal::open(file.string(), keep(3)).value();
  CHECK(ids_of(reopened->recent(0)) == std::vector<std::string>{"turn-4", "turn-5", "turn-6"});
}
