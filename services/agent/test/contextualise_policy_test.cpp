// When the question is rewritten (agent.contextualise), and how both retrievals are merged.
#include "nadine/agent/contextualise_policy.h"

#include <catch2/catch.hpp>
#include <set>

#include "fakes.h"
#include "nadine/agent/agent_config.h"

using namespace nadine::agent;
using namespace nadine::agent::testing;

namespace {

bool is_rewrite(const LlmRequest& r) {
  return !r.messages.empty() && r.messages[0].content.rfind("Given a chat history", 0) == 0;
}

int rewrites(const FakeLlm& llm) {
  int n = 0;
  for (const auto& r : llm.requests) n += is_rewrite(r) ? 1 : 0;
  return n;
}

struct Rig {
  AgentConfig config;
  FakeLlm llm;
  FakeTools tools;
  FakeMemory memory;
  RecordingSink sink;
  nadine::ManualClock clock{1'000'000'000};
  std::unique_ptr<DialogueManager> agent;
  int n = 0;
  explicit Rig(std::string mode) {
    config.contextualise = std::move(mode);
    agent = std::make_unique<DialogueManager>(config, llm, tools, memory, sink, clock);
  }
  void say(const std::string& text) {
    CancelToken cancel;
    agent->handle_utterance({"utt-" + std::to_string(++n), "u-1", text, 1.0, true}, cancel);
  }
};

}  // namespace

TEST_CASE("an utterance that refers back to the conversation is told from a self-contained one") {
  struct Row {
    const char* utterance;
    bool refers_back;
  };
  const std::vector<Row> table = {
      // Self-contained: retrieval on the raw words is as good as on any rewrite.
      {"When is breakfast served?", false},
      {"What did I tell you about my garden?", false},
      {"When does the pool open?", false},
      {"Tell me about the museum tour", false},
      {"Do you remember my cat?", false},
      {"Is there a pool in the hotel?", false},
      {"Are there any vegan dishes on the menu?", false},
      {"There's a concert tonight, isn't there", false},
      {"What's the weather like in Geneva this evening?", false},
      {"I have one cat and two dogs", false},
      {"My name is Mei and I grow tomatoes.", false},
      {"I'm Mei", false},
      {"Hello!", false},
      {"Thank you very much", false},
      {"Good morning Nadine", false},
      {"", false},
      // Pronouns and deictic words.
      {"Does it need much water?", true},
      {"What time does that open?", true},
      {"Is this one cheaper?", true},
      {"Are they open on Sundays?", true},
      {"Can you tell me more about them?", true},
      {"Who is he?", true},
      {"What is her name?", true},
      {"How do I get there?", true},
      {"Are those far from here?", true},
      {"I like these", true},
      {"What happened then?", true},
      {"Which one is closer to the station?", true},
      {"I'll take the same", true},
      {"I also play the piano", true},
      {"It\xE2\x80\x99s lovely", true},  // typographic apostrophe
      {"THAT sounds great", true},
      // Ellipsis: follow-ups that lean on the last exchange.
      {"And tomorrow?", true},
      {"but why", true},
      {"What about Paris?", true},
      {"how about the museum", true},
      {"Why?", true},
      {"In Paris?", true},
      {"Yes please", true},
      {"Tell me more", true},
      {"Can I come as well", true},
  };
  for (const auto& row : table) {
    INFO(row.utterance);
    const ReferenceCheck check = check_reference(row.utterance);
    CHECK(check.refers_back == row.refers_back);
    CHECK(check.reason.empty() != row.refers_back);  // a reason exactly when it refers back
  }
}

TEST_CASE("the plan: never without history, the mode decides after") {
  CHECK(plan_rewrite("always", false, "Does it need water?") == RewritePlan::kNone);
  CHECK(plan_rewrite("auto", false, "Does it need water?") == RewritePlan::kNone);
  CHECK(plan_rewrite("always", true, "When is breakfast served?") == RewritePlan::kSequential);
  CHECK(plan_rewrite("never", true, "Does it need water?") == RewritePlan::kNone);
  CHECK(plan_rewrite("auto", true, "When is breakfast served?") == RewritePlan::kNone);
  CHECK(plan_rewrite("auto", true, "Does it need water?") == RewritePlan::kParallel);
}

TEST_CASE("merged retrievals keep one entry per id with the better score, best first, at most k") {
  const std::vector<Passage> raw = {{"a", "A", "", 0.9, 0, 0}, {"b", "B", "", 0.5, 0, 0}, {"c", "C", "", 0.4, 0, 0}};
  const std::vector<Passage> rewritten = {{"b", "B", "", 0.8, 0, 0}, {"d", "D", "", 0.45, 0, 0}, {"a", "A", "", 0.1, 0, 0}};
  const auto merged = merge_passages(raw, rewritten, 3);
  REQUIRE(merged.size() == 3);
  CHECK(merged[0].id == "a");
  CHECK(merged[0].score == 0.9);
  CHECK(merged[1].id == "b");
  CHECK(merged[1].score == 0.8);
  CHECK(merged[2].id == "d");
  CHECK(merge_passages(raw, {}, 5).size() == 3);
  CHECK(merge_passages({}, {}, 5).empty());
}

TEST_CASE("auto: a self-contained second turn sends no contextualiser request") {
  Rig rig("auto");
  rig.say("Hello, I'm Mei and I grow tomatoes.");
  rig.say("When is breakfast served?");
  REQUIRE(rig.llm.requests.size() == 2);  // two answers, no rewrite
  CHECK(rewrites(rig.llm) == 0);
  CHECK(rig.memory.queries.back().second == "When is breakfast served?");
}

TEST_CASE("auto: a turn that refers back is rewritten, and both retrievals are merged") {
  Rig rig("auto");
  rig.memory.knowledge = {{"k-tomato", "Tomatoes need water every day in summer.", "garden.md", 0.7, 0, 0}};
  rig.say("I grow tomatoes on my balcony.");
  rig.llm.replies.push_back({{"Do tomatoes need much water?"}});  // the rewrite
  rig.llm.replies.push_back({{answer_json("Yes, every day in summer.")}});
  rig.say("Does it need much water?");
  REQUIRE(rig.llm.requests.size() == 3);
  CHECK(is_rewrite(rig.llm.requests[1]));
  std::set<std::string> queries;
  for (const auto& [user, query] : rig.memory.queries) queries.insert(query);
  CHECK(queries.count("Does it need much water?") == 1);      // the raw utterance, meanwhile
  CHECK(queries.count("Do tomatoes need much water?") == 1);  // and the rewrite
  // The same passage found by both queries is in the prompt once.
  const std::string ins = rig.agent->last_prompt()[1].content;
  const auto first = ins.find("Tomatoes need water");
  REQUIRE(first != std::string::npos);
  CHECK(ins.find("Tomatoes need water", first + 1) == std::string::npos);
}

TEST_CASE("always: every turn with history is rewritten and retrieval uses the rewrite only") {
  Rig rig("always");
  rig.say("I grow tomatoes.");
  rig.llm.replies.push_back({{"When is breakfast served at the hotel?"}});
  rig.llm.replies.push_back({{answer_json("At seven.")}});
  const std::size_t before = rig.memory.queries.size();
  rig.say("When is breakfast served?");
  CHECK(rewrites(rig.llm) == 1);
  REQUIRE(rig.memory.queries.size() == before + 2);  // knowledge and episodic, once each
  for (std::size_t i = before; i < rig.memory.queries.size(); ++i)
    CHECK(rig.memory.queries[i].second == "When is breakfast served at the hotel?");
}

TEST_CASE("never: no rewrite even for an utterance that refers back") {
  Rig rig("never");
  rig.say("I grow tomatoes.");
  rig.say("Does it need much water?");
  CHECK(rewrites(rig.llm) == 0);
  CHECK(rig.memory.queries.back().second == "Does it need much water?");
}

TEST_CASE("agent.contextualise takes always, auto, never, and the old booleans") {
  auto read = [](const std::string& value) {
    auto root = nadine::ConfigNode::parse("agent:\n  contextualise: " + value + "\n", "robot.yaml");
    return read_agent_config(root.child("agent")).contextualise;
  };
  CHECK(AgentConfig{}.contextualise == "auto");
  CHECK(read("always") == "always");
  CHECK(read("auto") == "auto");
  CHECK(read("never") == "never");
  CHECK(read("true") == "always");  // what the boolean meant: every turn with history
  CHECK(read("false") == "never");
  CHECK_THROWS_WITH(read("sometimes"), Catch::Contains("agent.contextualise"));
}
