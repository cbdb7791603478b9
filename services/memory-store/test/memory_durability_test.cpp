// kill -9 during ingestion: a child process ingests and reports every acknowledged turn through a
// pipe; the parent kills it mid-stream, reopens the store and checks that nothing acknowledged is
// lost and that every index agrees with SQLite.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <set>

#include "nadine/memory/memory_store.h"
#include "store_test_util.h"

using namespace nadine::memory;
using namespace nadine::memory::testing;

namespace {

[[noreturn]] void ingest_forever(const MemoryConfig& config, int ack_fd) {
  auto store = MemoryStore::open(config);
  if (!store.ok()) _exit(3);
  for (int session = 0;; ++session) {
    const std::string user = "u" + std::to_string(session % 5);
    for (int i = 0; i < 13; ++i) {
      auto t = turn(user, "s" + std::to_string(session), i, "turn " + std::to_string(i) + " of session " + std::to_string(session),
                    i == 12);
      auto r = (*store)->append_turns({t});
      if (!r.ok()) _exit(4);
      const std::string line = t.turn_id + "\n";
      if (write(ack_fd, line.data(), line.size()) != static_cast<ssize_t>(line.size())) _exit(5);
    }
  }
}

}  // namespace

TEST_CASE("kill -9 during ingestion loses no acknowledged turn and leaves indexes consistent", "[store][durability]") {
  const auto dir = fresh_dir("kill9");
  auto config = test_config(dir);
  config.snapshot_every = 3;  // snapshots are written all the time, so the kill can land inside one
  config.flush_sessions_on_close = false;

  for (int round = 0; round < 3; ++round) {
    int fds[2];
    REQUIRE(pipe(fds) == 0);
    const pid_t child = fork();
    REQUIRE(child >= 0);
    if (child == 0) {
      close(fds[0]);
      ingest_forever(config, fds[1]);
    }
    close(fds[1]);
    std::set<std::string> acked;
    std::string buffer;
    char chunk[4096];
    const std::size_t target = 150 + 70 * round;
    while (acked.size() < target) {
      const ssize_t got = read(fds[0], chunk, sizeof chunk);
      REQUIRE(got > 0);
      buffer.append(chunk, static_cast<std::size_t>(got));
      std::size_t nl;
      while ((nl = buffer.find('\n')) != std::string::npos) {
        acked.insert(buffer.substr(0, nl));
        buffer.erase(0, nl + 1);
      }
    }
    REQUIRE(kill(child, SIGKILL) == 0);
    int status = 0;
    REQUIRE(waitpid(child, &status, 0) == child);
    CHECK(WIFSIGNALED(status));
    // Acks written after our last read are acknowledged too.
    while (true) {
      const ssize_t got = read(fds[0], chunk, sizeof chunk);
      if (got <= 0) break;
      buffer.append(chunk, static_cast<std::size_t>(got));
    }
    std::size_t nl;
    while ((nl = buffer.find('\n')) != std::string::npos) {
      acked.insert(buffer.substr(0, nl));
      buffer.erase(0, nl + 1);
    }
    close(fds[0]);

    auto store = MemoryStore::open(config);
    REQUIRE(store.ok());
    std::set<std::string> stored;
    for (int u = 0; u < 5; ++u) {
      auto j = nlohmann::json::parse(*(*store)->export_user("u" + std::to_string(u), false));
      for (const auto& t : j["turns"]) stored.insert(t["turn_id"].get<std::string>());
    }
    for (const auto& id : acked) {
      INFO("turn " << id);
      CHECK(stored.count(id) == 1);
    }
    auto problems = (*store)->check_consistency();
    REQUIRE(problems.ok());
    for (const auto& p : *problems) INFO(p);
    CHECK(problems->empty());
    // A replay of everything acknowledged adds nothing.
    std::vector<TurnInput> replay;
    for (const auto& id : acked) {
      TurnInput t;
      t.turn_id = id;
      t.user_id = id.substr(0, id.find('/'));
      t.session_id = "x";
      t.role = "user";
      t.text = "replayed";
      replay.push_back(t);
    }
    auto r = (*store)->append_turns(replay);
    REQUIRE(r.ok());
    CHECK(r->accepted == 0);
    CHECK(r->duplicates == static_cast<int>(acked.size()));
  }
}
