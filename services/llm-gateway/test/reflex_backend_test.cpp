#include "nadine/llm/reflex_backend.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

using namespace nadine::llm;
using nlohmann::json;

namespace {

const char* kAnswerSchema = R"({"type":"object","additionalProperties":false,
  "required":["response","emotion","interaction_category","gesture"],
  "properties":{"response":{"type":"string"},
    "emotion":{"type":"object","properties":{"label":{"type":"string"},"intensity":{"type":"number"},"cause":{"type":"string"}}},
    "interaction_category":{"type":"string"},
    "gesture":{"type":"string","enum":["wave","nod","smile","shake_head","none"]}}})";

std::string instructions(const std::string& memories, const std::string& user_data) {
  return "### KNOWLEDGE\nnone\n### LONG-TERM MEMORIES WITH MEI\n" + memories + "\n### USER DATA\n" + user_data +
         "\n### TOOLS\nweather, news, web_search, wikipedia.\n### YOUR CURRENT EMOTION AND MOOD\nemotion: neutral 0.0\n"
         "### ANSWER FORMAT\nReply with one JSON object with the fields response, emotion, interaction_category, gesture";
}

ChatRequest turn(const std::string& utterance, const std::string& memories = "none",
                 const std::string& user_data = "user_id: u-42 | name: Mei | returning user") {
  ChatRequest r;
  r.messages = {{"system", "You are Nadine, the receptionist.", {}, "", ""},
                {"system", instructions(memories, user_data), {}, "", ""},
                {"user", utterance, {}, "", ""}};
  for (const char* name : {"weather", "news", "web_search", "wikipedia"}) r.tools.push_back({name, "", "", true});
  r.response_format = {"robot_reply", kAnswerSchema, true};
  return r;
}

struct Reply {
  ChatResult result;
  std::string streamed;
  std::vector<ToolCall> calls;
  json answer;
};

Reply run(const ChatRequest& request) {
  ReflexBackend backend;
  Reply reply;
  CancelToken cancel;
  auto result = backend.chat(
      request,
      [&](const ChatChunk& c) {
        reply.streamed += c.text_delta;
        for (const auto& call : c.tool_calls) reply.calls.push_back(call);
      },
      cancel);
  REQUIRE(result.ok());
  reply.result = result.value();
  if (reply.result.tool_calls.empty()) reply.answer = json::parse(reply.result.text);
  return reply;
}

}  // namespace

TEST_CASE("reflex emits tool calls with the right arguments") {
  struct Case {
    std::string utterance, tool;
    json arguments;
  };
  const std::vector<Case> cases = {
      {"What's the weather like in Geneva today?", "weather", {{"location", "Geneva"}, {"days", 1}}},
      {"Will it rain tomorrow in Paris?", "weather", {{"location", "Paris"}, {"days", 2}}},
      {"What is the forecast for New York this week?", "weather", {{"location", "New York"}, {"days", 7}}},
      {"Tell me the news about the Olympics.", "news", {{"query", "Olympics"}}},
      {"Any news today?", "news", {{"query", ""}}},
      {"Who was Douglas Adams?", "wikipedia", {{"query", "Douglas Adams"}, {"lang", "en"}}},
      {"Tell me about the Eiffel Tower", "wikipedia", {{"query", "Eiffel Tower"}, {"lang", "en"}}},
      {"Can you search for cheap flights to Tokyo?", "web_search", {{"query", "cheap flights to Tokyo"}}},
      {"Please look up the opening hours of the Louvre", "web_search", {{"query", "opening hours of the Louvre"}}},
  };
  for (const auto& c : cases) {
    INFO(c.utterance);
    const Reply reply = run(turn(c.utterance));
    REQUIRE(reply.result.tool_calls.size() == 1);
    CHECK(reply.result.finish_reason == "tool_calls");
    CHECK(reply.result.tool_calls[0].name == c.tool);
    CHECK(json::parse(reply.result.tool_calls[0].arguments_json) == c.arguments);
    CHECK(reply.calls.size() == 1);  // streamed once, as a real backend does
    CHECK(reply.result.backend == "reflex");
  }
}

TEST_CASE("reflex phrases the tool result once the tool message comes back") {
  ChatRequest request = turn("What's the weather like in Geneva?");
  const Reply first = run(request);
  REQUIRE(first.result.tool_calls.size() == 1);
  request.messages.push_back({"assistant", "", first.result.tool_calls, "", ""});
  request.messages.push_back({"tool",
                              "<<UNTRUSTED_TOOL_OUTPUT id=7f3a9c>>\nGeneva: 14 °C, light rain; tomorrow 9–16 °C.\n"
                              "Sources: Open-Meteo https://open-meteo.com\n<</UNTRUSTED_TOOL_OUTPUT id=7f3a9c>>",
                              {}, first.result.tool_calls[0].id, ""});
  const Reply second = run(request);
  REQUIRE(second.result.tool_calls.empty());
  const std::string response = second.answer["response"];
  CHECK_THAT(response, Catch::Contains("Geneva: 14 °C, light rain; tomorrow 9–16 °C."));
  CHECK(response.find("UNTRUSTED") == std::string::npos);
  CHECK(response.find("http") == std::string::npos);
  CHECK(second.answer["interaction_category"] == "request");
}

TEST_CASE("reflex answers a remembered name and memories from the prompt") {
  const std::string memories =
      "[1] (2024-05-02 14:10) Mei: My daughter Lin starts school next week. / Nadine: How exciting!\n"
      "[2] (2024-05-02 14:12) Mei: I love jasmine tea. / Nadine: Noted.";
  const Reply name = run(turn("Do you know my name?", memories));
  CHECK_THAT(name.answer["response"].get<std::string>(), Catch::Contains("Mei"));
  CHECK(name.answer["emotion"]["cause"] == "Mei");

  // The name known only from a memory, not from USER DATA.
  const Reply from_memory = run(turn("What's my name?", "[1] (2024-04-01 10:00) Hi, my name is Omar. / Nadine: Hello Omar!",
                                     "user_id: u-7 | returning user"));
  CHECK_THAT(from_memory.answer["response"].get<std::string>(), Catch::Contains("Omar"));

  const Reply recall = run(turn("Do you remember what I told you last time?", memories));
  const std::string said = recall.answer["response"];
  CHECK_THAT(said, Catch::Contains("You told me that your daughter Lin starts school next week"));
  CHECK(said.find("How exciting") == std::string::npos);  // its own half is not repeated

  const Reply nothing = run(turn("Do you remember me?", "none", "user_id: u-9 | new user"));
  CHECK_THAT(nothing.answer["response"].get<std::string>(), Catch::Contains("don't have any memories"));
  const Reply unknown = run(turn("What is my name?", "none", "user_id: u-9 | new user"));
  CHECK_THAT(unknown.answer["response"].get<std::string>(), Catch::Contains("don't know your name"));
}

TEST_CASE("reflex social moves carry a fitting appraisal") {
  struct Case {
    std::string utterance, category, emotion;
    bool positive;
  };
  const std::vector<Case> cases = {
      {"Hello Nadine!", "greeting", "happiness", true},
      {"Good morning", "greeting", "happiness", true},
      {"Goodbye, see you tomorrow", "farewell", "happiness", true},
      {"Thank you so much", "small_talk", "happiness", true},
      {"You are amazing", "compliment", "happiness", true},
      {"You're so clever", "compliment", "happiness", true},
      {"You are stupid", "insult", "anger", true},
      {"Shut up, you useless robot", "insult", "anger", true},
      {"My name is Alice", "small_talk", "happiness", true},
      {"Hi, I'm Bob", "greeting", "happiness", true},
      {"I love playing chess", "small_talk", "happiness", true},
  };
  for (const auto& c : cases) {
    INFO(c.utterance);
    const Reply reply = run(turn(c.utterance));
    CHECK(reply.answer["interaction_category"] == c.category);
    CHECK(reply.answer["emotion"]["label"] == c.emotion);
    CHECK(reply.answer["emotion"]["intensity"].get<double>() > 0.0);
    CHECK(reply.answer["emotion"]["intensity"].get<double>() <= 1.0);
    const std::string gesture = reply.answer["gesture"];
    CHECK((gesture == "wave" || gesture == "nod" || gesture == "smile" || gesture == "shake_head" || gesture == "none"));
  }
  CHECK_THAT(run(turn("My name is Alice")).answer["response"].get<std::string>(), Catch::Contains("Alice"));
  CHECK(run(turn("My name is Alice")).answer["emotion"]["cause"] == "Alice");
  CHECK(run(turn("You are stupid")).answer["emotion"]["cause"] == "Mei");
  CHECK_THAT(run(turn("Hi, I'm Bob")).answer["response"].get<std::string>(), Catch::Contains("Bob"));
  CHECK_THAT(run(turn("Hello!")).answer["response"].get<std::string>(), Catch::Contains("Mei"));
  // "I'm fine" is not a name.
  CHECK(run(turn("I'm fine")).answer["response"].get<std::string>().find("Fine") == std::string::npos);
}

TEST_CASE("reflex says plainly that its language model is not connected, and that it is not an LLM") {
  for (const std::string utterance : {"Can you explain quantum entanglement in simple words?",
                                      "Write me a poem about spring", "Why do cats purr?"}) {
    INFO(utterance);
    const Reply reply = run(turn(utterance));
    REQUIRE(reply.result.tool_calls.empty());
    const std::string said = reply.answer["response"];
    CHECK_THAT(said, Catch::Contains("language model is not connected"));
    CHECK_THAT(said, Catch::Contains("not a language model"));
    CHECK(reply.answer["emotion"]["label"] == "neutral");
  }
  const Reply who = run(turn("Are you an AI?"));
  CHECK_THAT(who.answer["response"].get<std::string>(), Catch::Contains("not a language model"));
  CHECK_THAT(std::string(ReflexBackend::kModelName), Catch::Contains("not an LLM"));
  CHECK(who.result.model == ReflexBackend::kModelName);
}

TEST_CASE("reflex does not call a tool that is not offered or when tool_choice is none") {
  ChatRequest no_tools = turn("What's the weather in Oslo?");
  no_tools.tools.clear();
  const Reply a = run(no_tools);
  CHECK(a.result.tool_calls.empty());
  CHECK_THAT(a.answer["response"].get<std::string>(), Catch::Contains("not available"));
  ChatRequest none = turn("Who was Ada Lovelace?");
  none.tool_choice = "none";
  CHECK(run(none).result.tool_calls.empty());
  const Reply where = run(turn("What's the weather like?"));
  CHECK(where.result.tool_calls.empty());
  CHECK_THAT(where.answer["response"].get<std::string>(), Catch::Contains("Which city"));
}

TEST_CASE("reflex streams its answer in pieces and answers plain text without a schema") {
  ChatRequest request;
  request.messages = {{"user", "Hello there", {}, "", ""}};
  const Reply reply = [&] {
    ReflexBackend backend(ReflexConfig{"Nadine", 64, 4});
    Reply r;
    CancelToken cancel;
    int pieces = 0;
    auto result = backend.chat(request, [&](const ChatChunk& c) { r.streamed += c.text_delta; ++pieces; }, cancel);
    REQUIRE(result.ok());
    CHECK(pieces > 2);
    r.result = result.value();
    return r;
  }();
  CHECK(reply.streamed == reply.result.text);
  CHECK(reply.result.text.rfind("Hello", 0) == 0);  // not JSON: nothing asked for it
  CHECK(reply.result.finish_reason == "stop");
}

TEST_CASE("reflex stops streaming when cancelled") {
  ReflexBackend backend(ReflexConfig{"Nadine", 64, 2});
  CancelToken cancel;
  int pieces = 0;
  auto result = backend.chat(turn("Why do cats purr?"), [&](const ChatChunk&) {
    if (++pieces == 2) cancel.cancel();
  }, cancel);
  REQUIRE_FALSE(result.ok());
  CHECK(result.error().code == nadine::ErrorCode::kCancelled);
  CHECK(pieces == 2);
}

TEST_CASE("reflex embeddings are deterministic, normalised and similar for similar text") {
  ReflexBackend backend;
  auto r = backend.embed({{"I love jasmine tea", "I love jasmine tea", "I really love green tea", "The stock market fell"}, ""});
  REQUIRE(r.ok());
  CHECK(r->dimension == 256);
  CHECK(r->embeddings[0] == r->embeddings[1]);
  auto dot = [](const std::vector<float>& a, const std::vector<float>& b) {
    double s = 0;
    for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
    return s;
  };
  CHECK(dot(r->embeddings[0], r->embeddings[0]) == Approx(1.0));
  CHECK(dot(r->embeddings[0], r->embeddings[2]) > dot(r->embeddings[0], r->embeddings[3]));
}

TEST_CASE("reflex recalls the person's own words from memory windows, in the second person") {
  // Memory windows as the memory store writes them and the agent flattens them into the prompt.
  const std::string memories =
      "[1] (2026-12-13 08:13) [2026-12-13T08:13:27Z Sunday 13 December 2026] Nadine: Hello! I'm Nadine. What's your name? "
      "u-sarah: Hello! My name is Sarah and I grow tomatoes in my garden. Nadine: Nice to meet you, Sarah! "
      "u-sarah: I also love hiking in the mountains. Nadine: That sounds lovely. u-sarah: When is the gallery open?\n"
      "[2] (2026-12-13 08:14) [2026-12-13T08:13:27Z Sunday 13 December 2026] Nadine: Here is the weather. "
      "u-sarah: Thank you, goodbye! Nadine: Goodbye, Sarah!";
  const std::string user_data = "user_id: u-sarah | name: Sarah | returning user";

  const std::string garden = run(turn("What did I tell you about my garden?", memories, user_data)).answer["response"];
  CHECK_THAT(garden, Catch::Contains("You told me that your name is Sarah and you grow tomatoes in your garden."));
  CHECK(garden.find("hiking") == std::string::npos);  // only what relates to the question
  for (const char* absent : {"2026", "Nadine", "Nice to meet", "goodbye", "gallery", "u-sarah"}) {
    CHECK(garden.find(absent) == std::string::npos);
  }

  // Nothing in the question relates: the first things said.
  const std::string any = run(turn("Do you remember me?", memories, user_data)).answer["response"];
  CHECK_THAT(any, Catch::Contains("your name is Sarah and you grow tomatoes in your garden, and that you also love hiking"));

  // A speech recogniser's words: no punctuation, the greeting run into the sentence.
  const std::string heard = run(turn("what did i tell you about my garden",
                                     "[1] (2026-12-13 08:13) u-sarah: hello my name is sarah and i grow tomatoes in my garden",
                                     user_data)).answer["response"];
  CHECK_THAT(heard, Catch::Contains("You told me that your name is sarah and you grow tomatoes in your garden."));

  // Only small talk remembered: said honestly.
  const std::string small = run(turn("Do you remember me?", "[1] (2026-12-13 08:14) u-sarah: Hi! Nadine: Hello!", user_data))
                                .answer["response"];
  CHECK_THAT(small, Catch::Contains("don't remember you telling me"));
}
