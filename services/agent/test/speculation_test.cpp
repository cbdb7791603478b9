// Speculative answers: a tentative final starts the turn at once, the output is held until the
// turn is confirmed, and a cancelled one leaves no speech, no turn (journal, memory store) and no
// history behind. In process, with the agent's fakes.
#include <catch2/catch.hpp>

#include <thread>

#include "fakes.h"
#include "nadine/agent/dialogue_manager.h"
#include "nadine/agent/speculation.h"

using namespace nadine::agent;
using namespace nadine::agent::testing;

namespace {

struct Rig {
  AgentConfig config;
  FakeLlm llm;
  FakeTools tools;
  FakeMemory memory;
  RecordingSink sink;
  nadine::ManualClock clock{1'000'000'000};
  std::unique_ptr<DialogueManager> agent;

  explicit Rig(AgentConfig c = {}) : config(std::move(c)) {
    config.use_tools = false;
    agent = std::make_unique<DialogueManager>(config, llm, tools, memory, sink, clock);
  }
};

UtteranceIn utterance(const std::string& id, const std::string& text) { return {id, "u-1", text, 1.0, true}; }

// Polls `done` (the turn runs on another thread; nothing here depends on how long it takes).
template <class F>
void until(F done) {
  while (!done()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

bool nothing_out(const RecordingSink& sink) { return sink.segments.empty() && sink.turns.empty() && sink.states.empty(); }

}  // namespace

TEST_CASE("a speculation holds output until confirmed, then passes it on in order", "[speculation]") {
  RecordingSink sink;
  Speculation s(sink, "utt-1", "Are you a robot?");
  CHECK(s.same_turn("utt-1", "are you a robot"));
  CHECK(s.same_turn("utt-1", "  Are you  a robot "));
  CHECK_FALSE(s.same_turn("utt-1", "are you a robot too"));
  CHECK_FALSE(s.same_turn("utt-2", "are you a robot"));
  s.on_turn({"t1", "u-1", "s", "user", "are you a robot", 0, false});
  s.on_status(AgentState::kThinking, "u-1", "s");
  CHECK(nothing_out(sink));
  CHECK(s.held() == 2);
  s.confirm();
  REQUIRE(sink.turns.size() == 1);
  REQUIRE(sink.states.size() == 1);
  ResponseSegment seg;
  seg.text = "Yes.";
  s.on_segment(seg);
  CHECK(sink.segments.size() == 1);  // straight through now
  s.cancel();                        // too late: no effect
  CHECK(s.outcome() == Speculation::Outcome::kConfirmed);
}

TEST_CASE("a cancelled speculation drops what it held and everything after", "[speculation]") {
  RecordingSink sink;
  Speculation s(sink, "utt-1", "hello");
  s.on_status(AgentState::kThinking, "u-1", "s");
  s.cancel();
  s.on_segment(ResponseSegment{});
  s.confirm();  // too late
  CHECK(s.outcome() == Speculation::Outcome::kCancelled);
  CHECK(nothing_out(sink));
  CHECK(s.held() == 0);
}

TEST_CASE("a speculative answer cancelled before it is done is never spoken nor stored", "[speculation]") {
  Rig rig;
  rig.llm.replies.push_back({{}, {}, nadine::ErrorCode::kInternal, false, true});  // streams nothing until cancelled
  Speculation speculation(rig.sink, "utt-1", "I went to the market and");
  nadine::CancelToken cancel;
  std::thread turn([&] { rig.agent->handle_utterance(utterance("utt-1", "I went to the market and"), cancel, &speculation); });
  until([&] { return rig.llm.streaming.load() || !rig.memory.queries.empty(); });
  until([&] { return rig.agent->last_prompt().size() > 0; });  // retrieval done, the prompt built, the LLM next, the LLM started at once
  CHECK_FALSE(rig.memory.queries.empty());
  // The person goes on speaking: asr-bridge cancels, and the adapter cancels the call too.
  speculation.cancel();
  cancel.cancel();
  turn.join();
  CHECK(nothing_out(rig.sink));
  CHECK(rig.agent->history_of("u-1").empty());
  CHECK(rig.agent->counters().turns == 0);
  CHECK(rig.agent->counters().speculations == 1);
  CHECK(rig.agent->counters().speculations_cancelled == 1);
  CHECK(rig.agent->counters().barge_ins == 0);

  // The whole sentence then comes as a final: only it is in the history and the turns.
  rig.llm.replies.push_back({{answer_json("What did you buy?")}});
  nadine::CancelToken next;
  rig.agent->handle_utterance(utterance("utt-1", "I went to the market and bought bread"), next);
  REQUIRE(rig.sink.turns.size() == 2);
  CHECK(rig.sink.turns[0].text == "I went to the market and bought bread");
  CHECK(rig.sink.turns[1].text == "What did you buy?");
  const auto history = rig.agent->history_of("u-1");
  REQUIRE(history.size() == 2);
  CHECK(history[0].content == "I went to the market and bought bread");
}

TEST_CASE("a speculative answer finished before the cancellation is dropped whole", "[speculation]") {
  Rig rig;
  rig.llm.replies.push_back({{answer_json("Yes, I am a social robot. I was built in Singapore.")}});
  Speculation speculation(rig.sink, "utt-1", "are you a robot");
  nadine::CancelToken cancel;
  std::thread turn([&] { rig.agent->handle_utterance(utterance("utt-1", "are you a robot"), cancel, &speculation); });
  // The answer is ready and waits: user turn, thinking, the reply's segments, assistant turn are
  // all still unsent.
  until([&] { return rig.llm.completed.load() == 1; });
  CHECK(nothing_out(rig.sink));
  speculation.cancel();
  turn.join();
  CHECK(nothing_out(rig.sink));
  CHECK(rig.agent->history_of("u-1").empty());
  CHECK(rig.agent->counters().speculations_cancelled == 1);
}

TEST_CASE("a confirmed speculative answer is spoken, journalled and kept like any other", "[speculation]") {
  Rig rig;
  rig.llm.replies.push_back({{answer_json("Yes, I am a social robot. I was built in Singapore.", "happiness", 0.4)}});
  Speculation speculation(rig.sink, "utt-1", "are you a robot");
  nadine::CancelToken cancel;
  std::thread turn([&] { rig.agent->handle_utterance(utterance("utt-1", "are you a robot"), cancel, &speculation); });
  until([&] { return rig.llm.completed.load() == 1; });
  CHECK(nothing_out(rig.sink));
  speculation.confirm();
  turn.join();
  REQUIRE(rig.sink.turns.size() == 2);
  CHECK(rig.sink.turns[0].role == "user");
  CHECK(rig.sink.turns[1].role == "assistant");
  CHECK(rig.sink.spoken() == "Yes, I am a social robot. I was built in Singapore.");
  REQUIRE_FALSE(rig.sink.states.empty());
  CHECK(rig.sink.states.front() == AgentState::kThinking);
  CHECK(rig.sink.states.back() == AgentState::kSpeaking);
  const auto history = rig.agent->history_of("u-1");
  REQUIRE(history.size() == 2);
  CHECK(history[0].content == "are you a robot");
  CHECK(history[1].role == "assistant");
  CHECK(rig.agent->counters().turns == 1);
  CHECK(rig.agent->counters().speculations_cancelled == 0);
}

TEST_CASE("confirmed while the answer streams: the first sentence goes out at once", "[speculation]") {
  Rig rig;
  Speculation speculation(rig.sink, "utt-1", "tell me about yourself");
  // Confirm as soon as the first streamed sentence is held, before the LLM has finished.
  rig.llm.replies.push_back({{"{\"response\": \"I am Nadine. ", "I like people.\", \"emotion\": {\"label\": \"neutral\", "
                              "\"intensity\": 0, \"cause\": \"none\"}, \"interaction_category\": \"other\", \"gesture\": \"none\"}"}});
  nadine::CancelToken cancel;
  std::thread confirmer([&] {
    until([&] { return speculation.held() >= 3; });  // user turn, thinking, first segment
    speculation.confirm();
  });
  rig.agent->handle_utterance(utterance("utt-1", "tell me about yourself"), cancel, &speculation);
  confirmer.join();
  CHECK(rig.sink.spoken() == "I am Nadine. I like people.");
  CHECK(rig.agent->history_of("u-1").size() == 2);
}

TEST_CASE("a speculation never decided is dropped after speculation_timeout_ms", "[speculation]") {
  AgentConfig c;
  c.speculation_timeout_ms = 100;
  Rig rig(c);
  rig.llm.replies.push_back({{answer_json("Hello.")}});
  Speculation speculation(rig.sink, "utt-1", "hello");
  nadine::CancelToken cancel;
  rig.agent->handle_utterance(utterance("utt-1", "hello"), cancel, &speculation);
  CHECK(speculation.outcome() == Speculation::Outcome::kCancelled);
  CHECK(nothing_out(rig.sink));
  CHECK(rig.agent->history_of("u-1").empty());
}
