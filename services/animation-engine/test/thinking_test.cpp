// The body while the agent thinks: the thinking event at once (gaze aversion), a small nod after a
// statement when the answer is later than thinking.backchannel_after_ms, none after a question or
// before that time, and the end of thinking. Manual ticks: the clock is the tick's argument.
#include <catch2/catch.hpp>

#include "test_support.h"

using namespace nadine::animation;
using namespace nadine::animation::testing;
using nadine::millis;
using nadine::Nanos;

namespace {

std::vector<std::string> kinds(const Recording& rec) {
  std::vector<std::string> out;
  for (const auto& b : rec.body) out.push_back(b.kind);
  return out;
}

const BodyEvent* find(const Recording& rec, const std::string& kind) {
  for (const auto& b : rec.body)
    if (b.kind == kind) return &b;
  return nullptr;
}

// The user's turn ends (`text`), the agent thinks for `think_ms`, then speaks.
Recording think(AnimationEngine& engine, const std::string& text, Nanos think_ms, Nanos* thinking_at = nullptr) {
  Recording rec;
  Nanos t = run(engine, 0, millis(200), rec);
  engine.on_user_utterance(text);
  engine.on_agent_status(AgentState::kThinking);
  if (thinking_at) *thinking_at = t;
  t = run(engine, t, millis(think_ms), rec);
  engine.on_agent_status(AgentState::kSpeaking);
  run(engine, t, millis(200), rec);
  return rec;
}

}  // namespace

TEST_CASE("questions and statements", "[thinking]") {
  CHECK(looks_like_question("Where do you live?"));
  CHECK(looks_like_question("where do you live"));
  CHECK(looks_like_question("are you a robot"));
  CHECK(looks_like_question("You like tea?"));
  CHECK(looks_like_question("  How  are you"));
  CHECK_FALSE(looks_like_question("I grow tomatoes in my garden."));
  CHECK_FALSE(looks_like_question("my name is peter"));
  CHECK_FALSE(looks_like_question("thank you very much"));
  CHECK_FALSE(looks_like_question(""));
  CHECK_FALSE(looks_like_question("whatever you say"));
}

TEST_CASE("a late answer to a statement gets a nod after backchannel_after_ms", "[thinking]") {
  auto engine = make_engine();
  Nanos at = 0;
  const Recording rec = think(*engine, "I grow tomatoes in my garden.", 1500, &at);
  CHECK(kinds(rec) == std::vector<std::string>{"thinking", "backchannel", "thinking_end"});
  const BodyEvent* thinking = find(rec, "thinking");
  const BodyEvent* nod = find(rec, "backchannel");
  const BodyEvent* end = find(rec, "thinking_end");
  REQUIRE(thinking);
  REQUIRE(nod);
  REQUIRE(end);
  CHECK(thinking->stamp == at);  // the first tick after the status: gaze averts at once
  CHECK(nod->stamp == at + millis(700));  // 700 ms is a whole number of 20 ms ticks
  CHECK(nod->elapsed_ms == Approx(700));
  CHECK(nod->detail == "agreement_nods");
  CHECK(end->detail == "status speaking");
  CHECK(end->elapsed_ms == Approx(1500));
  // The nod dips the head (head_pitch lower than without it) within its stroke, 250 ms in.
  const int pitch = channel("head_pitch");
  double lowest = 10;
  for (const auto& f : rec.frames)
    if (f.stamp > nod->stamp && f.stamp <= nod->stamp + millis(400)) lowest = std::min(lowest, static_cast<double>(f.values[pitch]));
  Recording quiet;  // the same thinking spell after a question: no nod
  auto other = make_engine();
  quiet = think(*other, "Where do you live?", 1500);
  double lowest_quiet = 10;
  for (const auto& f : quiet.frames)
    if (f.stamp > nod->stamp && f.stamp <= nod->stamp + millis(400)) lowest_quiet = std::min(lowest_quiet, static_cast<double>(f.values[pitch]));
  CHECK(lowest < lowest_quiet - 0.02);
}

TEST_CASE("no nod after a question, nor when the answer comes in time", "[thinking]") {
  {
    auto engine = make_engine();
    const Recording rec = think(*engine, "Where do you live?", 2000);
    CHECK(kinds(rec) == std::vector<std::string>{"thinking", "thinking_end"});
  }
  {
    auto engine = make_engine();
    const Recording rec = think(*engine, "I grow tomatoes.", 400);
    CHECK(kinds(rec) == std::vector<std::string>{"thinking", "thinking_end"});
    REQUIRE(find(rec, "thinking_end"));
    CHECK(find(rec, "thinking_end")->elapsed_ms == Approx(400));
  }
  {
    AnimationConfig c;
    c.thinking.backchannel_after_ms = 0;  // off
    auto engine = make_engine(c);
    const Recording rec = think(*engine, "I grow tomatoes.", 2000);
    CHECK(kinds(rec) == std::vector<std::string>{"thinking", "thinking_end"});
  }
  {
    AnimationConfig c;
    c.thinking.backchannel_after_ms = 300;
    auto engine = make_engine(c);
    Nanos at = 0;
    const Recording rec = think(*engine, "I grow tomatoes.", 1000, &at);
    REQUIRE(find(rec, "backchannel"));
    CHECK(find(rec, "backchannel")->stamp == at + millis(300));
  }
}

TEST_CASE("thinking config: defaults from config.yaml, bad values name their key", "[thinking][config]") {
  auto parse = [](const std::string& yaml) { return read_animation_config(nadine::ConfigNode::parse(yaml).child("animation")); };
  const AnimationConfig from_file =
      read_animation_config(nadine::ConfigNode::load_file(source_path("services/animation-engine/config.yaml"), false).child("animation"));
  CHECK(from_file.thinking.backchannel_after_ms == ThinkingConfig{}.backchannel_after_ms);
  CHECK(from_file.thinking.backchannel_category == ThinkingConfig{}.backchannel_category);
  CHECK(parse("animation:\n  thinking:\n    backchannel_after_ms: 900\n").thinking.backchannel_after_ms == 900);
  CHECK_THROWS_WITH(parse("animation:\n  thinking:\n    backchannel_after_ms: -1\n"),
                    Catch::Contains("animation.thinking.backchannel_after_ms"));
  CHECK_THROWS_WITH(parse("animation:\n  thinking:\n    backchannel_category: \"\"\n"),
                    Catch::Contains("animation.thinking.backchannel_category"));
  CHECK_THROWS_WITH(parse("animation:\n  thinking:\n    nod: yes\n"), Catch::Contains("unknown key"));
}
