// The agent's DDS adapter and its turn journal: turns the last run published are published again
// at start, and every new turn is on disk before it goes out (so none dies with the process).
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>

#include "agent_adapter.h"
#include "fakes.h"
#include "nadine/agent/turn_journal.h"
#include "nadine/dds/endpoint.h"
#include "nadine/dds/test_participants.h"
#include "nadine/dds/topics.h"
#include "nadine/text/utf8.h"

using namespace std::chrono_literals;
using namespace nadine::agent;
using namespace nadine::agent::testing;
namespace ndds = nadine::dds;
namespace fs = std::filesystem;

namespace {

std::set<std::string> journal_ids(const fs::path& file) {
  std::set<std::string> ids;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    auto turn = turn_from_json_line(line);
    if (turn) ids.insert(turn->turn_id);
  }
  return ids;
}

}  // namespace

TEST_CASE("the agent republishes the journal at start and journals each turn before publishing it") {
  const fs::path dir = fs::path(NADINE_BINARY_DIR) / "test-tmp" / "agent_dds" / "journal";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = dir / "agent_turns.jsonl";
  // What a run that was SIGKILLed left behind: two turns memory-store may never have seen.
  {
    auto journal = TurnJournal::open(file.string(), {}).value();
    TurnOut said{"turn-old-1", "u-1", "s-old", "user", "I grow tomatoes.", 1'700'000'000'000'000'000LL, false};
    TurnOut answered{"turn-old-2", "u-1", "s-old", "assistant", "Lovely!", 1'700'000'001'000'000'000LL, false};
    REQUIRE(journal->append(said).ok());
    REQUIRE(journal->append(answered).ok());
  }

  auto turns = ndds::Subscriber<nadine::DialogueTurn>::create(ndds::testing::participant("b"), ndds::topics::kDialogueTurn);
  REQUIRE(turns);
  auto utterances = ndds::Publisher<nadine::Utterance>::create(ndds::testing::participant("b"), ndds::topics::kUtterance);
  REQUIRE(utterances);

  FakeLlm llm;
  FakeTools tools;
  FakeMemory memory;
  AgentConfig config;
  auto adapter = AgentAdapter::create(ndds::testing::participant("a"), config, llm, tools, memory, dir.string());
  REQUIRE(adapter);

  // The replay reaches a late reader too (transient local), in the journal's order.
  REQUIRE((*turns)->wait_for_matched(1, 10s));
  auto first = (*turns)->wait_next(10s);
  auto second = (*turns)->wait_next(10s);
  REQUIRE(first);
  REQUIRE(second);
  CHECK(first->turn_id() == "turn-old-1");
  CHECK(first->text() == "I grow tomatoes.");
  CHECK(first->stamp_unix_ns() == 1'700'000'000'000'000'000LL);
  CHECK(second->turn_id() == "turn-old-2");
  CHECK(second->role() == "assistant");

  // A new exchange: each turn that arrives is in the journal already.
  REQUIRE((*utterances)->wait_for_matched(1, 10s));
  nadine::Utterance u;
  u.utterance_id("utt-1");
  u.user_id("u-1");
  u.text("When is breakfast served?");
  u.confidence(1.0f);
  u.is_final(true);
  REQUIRE((*utterances)->write(u));
  auto user_turn = (*turns)->wait_next(10s);
  REQUIRE(user_turn);
  CHECK(user_turn->role() == "user");
  CHECK(user_turn->text() == "When is breakfast served?");
  CHECK(journal_ids(file).count(user_turn->turn_id()) == 1);
  auto robot_turn = (*turns)->wait_next(10s);
  REQUIRE(robot_turn);
  CHECK(robot_turn->role() == "assistant");
  CHECK(robot_turn->text() == "Okay.");
  CHECK(journal_ids(file).count(robot_turn->turn_id()) == 1);
  CHECK(journal_ids(file).size() == 4);
}

TEST_CASE("journal_turns 0 turns the journal off: no file, no replay") {
  const fs::path dir = fs::path(NADINE_BINARY_DIR) / "test-tmp" / "agent_dds" / "off";
  fs::remove_all(dir);
  fs::create_directories(dir);
  FakeLlm llm;
  FakeTools tools;
  FakeMemory memory;
  AgentConfig config;
  config.journal_turns = 0;
  {
    auto adapter = AgentAdapter::create(ndds::testing::participant("a"), config, llm, tools, memory, dir.string());
    REQUIRE(adapter);
  }
  CHECK_FALSE(fs::exists(dir / "agent_turns.jsonl"));
}

TEST_CASE("an utterance with invalid UTF-8 is repaired at the boundary and answered; the agent lives on") {
  // What `printf 'My name is \xff\xfe Zo\xe9' | nadine chat` sent, which used to abort the agent in
  // the JSON library (type_error.316).
  const fs::path dir = fs::path(NADINE_BINARY_DIR) / "test-tmp" / "agent_dds" / "utf8";
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto turns = ndds::Subscriber<nadine::DialogueTurn>::create(ndds::testing::participant("b"), ndds::topics::kDialogueTurn);
  REQUIRE(turns);
  auto utterances = ndds::Publisher<nadine::Utterance>::create(ndds::testing::participant("b"), ndds::topics::kUtterance);
  REQUIRE(utterances);
  FakeLlm llm;
  FakeTools tools;
  FakeMemory memory;
  AgentConfig config;
  config.journal_turns = 10;
  auto adapter = AgentAdapter::create(ndds::testing::participant("a"), config, llm, tools, memory, dir.string());
  REQUIRE(adapter);
  REQUIRE((*utterances)->wait_for_matched(1, 10s));
  const std::string fffd = "\xEF\xBF\xBD";
  for (const std::string& text : {std::string("My name is \xff\xfe Zo\xe9"), std::string("caf\xe9 time")}) {
    nadine::Utterance u;
    u.utterance_id("utt-" + std::to_string(text.size()));
    u.user_id("u-4");
    u.text(text);
    u.confidence(1.0f);
    u.is_final(true);
    REQUIRE((*utterances)->write(u));
    auto user_turn = (*turns)->wait_next(10s);
    REQUIRE(user_turn);
    CHECK(user_turn->role() == "user");
    CHECK(nadine::text::is_valid_utf8(user_turn->text()));
    CHECK(user_turn->text().find(fffd) != std::string::npos);
    auto robot_turn = (*turns)->wait_next(10s);
    REQUIRE(robot_turn);
    CHECK(robot_turn->role() == "assistant");
  }
  CHECK(llm.requests.size() >= 2);  // the answers, and a question rewrite when one is asked for
  for (const auto& request : llm.requests) {
    for (const auto& m : request.messages) CHECK(nadine::text::is_valid_utf8(m.content));
  }
}

TEST_CASE("tentative utterances: a cancelled one leaves no turn and no response, a confirmed one is answered") {
  const fs::path dir = fs::path(NADINE_BINARY_DIR) / "test-tmp" / "agent_dds" / "tentative";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = dir / "agent_turns.jsonl";
  auto turns = ndds::Subscriber<nadine::DialogueTurn>::create(ndds::testing::participant("b"), ndds::topics::kDialogueTurn);
  REQUIRE(turns);
  auto responses =
      ndds::Subscriber<nadine::RobotResponse>::create(ndds::testing::participant("b"), ndds::topics::kRobotResponse);
  REQUIRE(responses);
  auto utterances = ndds::Publisher<nadine::Utterance>::create(ndds::testing::participant("b"), ndds::topics::kUtterance);
  REQUIRE(utterances);
  FakeLlm llm;
  // Every call gets the same answer ("Okay."): whether the cancelled tentative reached the LLM
  // before its cancellation depends on timing, and must not change what is said.
  FakeTools tools;
  FakeMemory memory;
  AgentConfig config;
  config.use_tools = false;
  auto adapter = AgentAdapter::create(ndds::testing::participant("a"), config, llm, tools, memory, dir.string());
  REQUIRE(adapter);
  REQUIRE((*utterances)->wait_for_matched(1, 10s));
  REQUIRE((*turns)->wait_for_matched(1, 10s));
  REQUIRE((*responses)->wait_for_matched(1, 10s));
  auto send = [&](const std::string& id, const std::string& text, bool is_final, const std::string& state) {
    nadine::Utterance u;
    u.utterance_id(id);
    u.user_id("u-7");
    u.text(text);
    u.confidence(1.0f);
    u.is_final(is_final);
    u.turn_state(state);
    REQUIRE((*utterances)->write(u));
  };
  // A pause after "and": tentative, then the person goes on (cancelled) and stops after an
  // unrelated question (the same utterance would continue; a new id shows the old one is void).
  send("utt-1", "I went to the market and", false, "tentative");
  send("utt-1", "", false, "cancelled");
  send("utt-2", "Are you a robot?", false, "tentative");
  send("utt-2", "are you a robot", true, "confirmed");
  auto user_turn = (*turns)->wait_next(10s);
  REQUIRE(user_turn);
  CHECK(user_turn->role() == "user");
  CHECK(user_turn->text() == "Are you a robot?");
  auto robot_turn = (*turns)->wait_next(10s);
  REQUIRE(robot_turn);
  CHECK(robot_turn->text() == "Okay.");
  auto response = (*responses)->wait_next(10s);
  REQUIRE(response);
  CHECK(response->utterance_id() == "utt-2");
  CHECK(response->text() == "Okay.");
  // Turns are published in order by one writer: nothing of utt-1 came before or after.
  CHECK_FALSE((*turns)->wait_next(300ms));
  CHECK_FALSE((*responses)->wait_next(300ms));
  CHECK(journal_ids(file).size() == 2);
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) CHECK(line.find("market") == std::string::npos);
}
