#include "nadine/llm/openai_wire.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "fixture_files.h"
#include "nadine/llm/sse_parser.h"
#include "nadine/text/utf8.h"

using namespace nadine::llm;
using nadine::ErrorCode;
using nadine::llm::testing::fixture;
using nadine::llm::testing::random_pieces;
using nlohmann::json;

namespace {

struct Streamed {
  std::string forwarded;
  nadine::Result<ChatResult> result = nadine::make_error(ErrorCode::kInternal, "not run");
};

Streamed run_sse(const std::string& body, unsigned seed) {
  Streamed out;
  ChatStreamAccumulator accumulator;
  std::optional<nadine::Error> failed;
  SseParser parser([&](const std::string& data) {
    if (failed) return;
    auto text = accumulator.add_event(data);
    if (!text) failed = text.error();
    else out.forwarded += *text;
  });
  for (const auto& piece : random_pieces(body, seed)) parser.feed(piece);
  parser.finish();
  out.result = failed ? nadine::Result<ChatResult>(*failed) : accumulator.finish();
  return out;
}

struct ExpectedCall {
  std::string file, id, name, arguments;
  int prompt_tokens, completion_tokens, total_tokens;
};

}  // namespace

TEST_CASE("streamed tool calls are assembled for every provider style") {
  const std::vector<ExpectedCall> cases = {
      {"openai_chat_stream_tool_call_gpt35.sse", "call_O17Uplv4lJvD6DVdIvFFeRMw", "test-tool",
       R"({"value":"Sparkle Day"})", 53, 17, 70},
      {"compat_deepseek_stream_tool_call.sse", "call_00_ioIn7yN9p1ZOMNpDLwd4MgAF", "weather",
       R"({"location": "San Francisco"})", 339, 83, 422},
      {"compat_xai_stream_tool_call.sse", "call_79382389", "weather", R"({"location":"San Francisco"})", 307, 26, 560},
      {"compat_qwen_stream_tool_call.sse", "call_eee11723464a4b9eb8cee71d", "weather",
       R"({"location": "San Francisco"})", 295, 22, 317},
      {"compat_groq_stream_tool_call.sse", "tk85n1k4m", "weather", "{}", 210, 15, 225},
  };
  for (const auto& c : cases) {
    for (unsigned seed : {1u, 2u, 3u}) {
      INFO(c.file << " seed " << seed);
      const Streamed s = run_sse(fixture(c.file), seed);
      REQUIRE(s.result.ok());
      const ChatResult& r = s.result.value();
      REQUIRE(r.tool_calls.size() == 1);
      CHECK(r.tool_calls[0].id == c.id);
      CHECK(r.tool_calls[0].name == c.name);
      CHECK(r.tool_calls[0].arguments_json == c.arguments);
      CHECK(json::parse(r.tool_calls[0].arguments_json).is_object());
      CHECK(r.finish_reason == "tool_calls");
      CHECK(r.usage.reported);
      CHECK(r.usage.prompt_tokens == c.prompt_tokens);
      CHECK(r.usage.completion_tokens == c.completion_tokens);
      CHECK(r.usage.total_tokens == c.total_tokens);
      CHECK(s.forwarded.empty());  // no speech text, however much reasoning came first
    }
  }
}

TEST_CASE("reasoning deltas are kept apart from the spoken text") {
  const Streamed deepseek = run_sse(fixture("compat_deepseek_stream_tool_call.sse"), 4);
  REQUIRE(deepseek.result.ok());
  CHECK(deepseek.result->text.empty());
  CHECK(deepseek.result->reasoning.rfind("The user", 0) == 0);
  const Streamed xai = run_sse(fixture("compat_xai_stream_tool_call.sse"), 4);
  REQUIRE(xai.result.ok());
  CHECK(xai.result->reasoning.rfind("First", 0) == 0);
}

TEST_CASE("a streamed text answer is forwarded piece by piece and matches the whole text") {
  const Streamed s = run_sse(fixture("openai_chat_stream_text_gpt41nano.sse"), 9);
  REQUIRE(s.result.ok());
  CHECK(s.result->text.size() == 1730);  // bytes of UTF-8
  CHECK(s.forwarded == s.result->text);
  CHECK(s.result->text.rfind("**Holiday Name:** Harmony Day", 0) == 0);
  CHECK(s.result->finish_reason == "stop");
  CHECK(s.result->model == "gpt-4.1-nano-2025-04-14");
  CHECK(s.result->usage.completion_tokens == 300);
}

TEST_CASE("the documented stream excerpt parses chunk by chunk") {
  ChatStreamAccumulator accumulator;
  std::string text;
  std::stringstream lines(fixture("openai_chat_completion_stream_docs_excerpt.txt"));
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] != '{') continue;  // the excerpt elides chunks with "...."
    auto delta = accumulator.add_event(line);
    REQUIRE(delta.ok());
    text += *delta;
  }
  auto result = accumulator.finish();
  REQUIRE(result.ok());
  CHECK(text == "Hello");
  CHECK(result->finish_reason == "stop");
}

TEST_CASE("a stream cut before finish_reason and [DONE] is a truncation error") {
  std::string body = fixture("openai_chat_stream_text_gpt41nano.sse");
  body = body.substr(0, body.size() / 2);
  const Streamed s = run_sse(body, 5);
  REQUIRE_FALSE(s.result.ok());
  CHECK(s.result.error().code == ErrorCode::kUnavailable);
  CHECK_THAT(s.result.error().message, Catch::Contains("cut"));
  CHECK_FALSE(s.forwarded.empty());  // what arrived was forwarded
}

TEST_CASE("a stream ending after finish_reason without [DONE] still completes") {
  std::string body = fixture("openai_chat_stream_tool_call_gpt35.sse");
  body = body.substr(0, body.find("data: [DONE]"));
  const Streamed s = run_sse(body, 6);
  REQUIRE(s.result.ok());
  CHECK(s.result->tool_calls.size() == 1);
}

TEST_CASE("an error object inside a stream ends it with that error") {
  ChatStreamAccumulator accumulator;
  REQUIRE(accumulator.add_event(R"({"choices":[{"index":0,"delta":{"content":"Hi"}}]})").ok());
  auto failed = accumulator.add_event(R"({"error":{"message":"model overloaded","type":"server_error","code":"overloaded"}})");
  REQUIRE_FALSE(failed.ok());
  CHECK_THAT(failed.error().message, Catch::Contains("model overloaded"));
  auto garbage = accumulator.add_event("{not json");
  REQUIRE_FALSE(garbage.ok());
  CHECK(garbage.error().code == ErrorCode::kMalformed);
}

TEST_CASE("tool calls are authoritative whatever finish_reason says, and missing ids are filled") {
  ChatStreamAccumulator accumulator;
  REQUIRE(accumulator.add_event(R"({"choices":[{"delta":{"tool_calls":[{"function":{"name":"news","arguments":""}}]}}]})").ok());
  REQUIRE(accumulator.add_event(R"({"choices":[{"delta":{},"finish_reason":"stop"}]})").ok());
  auto r = accumulator.finish();
  REQUIRE(r.ok());
  REQUIRE(r->tool_calls.size() == 1);
  CHECK(r->tool_calls[0].id == "call_0");
  CHECK(r->tool_calls[0].arguments_json == "{}");
  CHECK(r->finish_reason == "tool_calls");
}

TEST_CASE("parallel calls are emitted in index order even when they arrive out of order") {
  ChatStreamAccumulator accumulator;
  REQUIRE(accumulator.add_event(R"({"choices":[{"delta":{"tool_calls":[{"index":1,"id":"b","function":{"name":"news","arguments":"{}"}}]}}]})").ok());
  REQUIRE(accumulator.add_event(R"({"choices":[{"delta":{"tool_calls":[{"index":0,"id":"a","function":{"name":"weather","arguments":"{\"location\""}}]}}]})").ok());
  REQUIRE(accumulator.add_event(R"({"choices":[{"delta":{"tool_calls":[{"index":0,"function":{"arguments":":\"Oslo\",\"days\":1}"}}]},"finish_reason":"tool_calls"}]})").ok());
  auto r = accumulator.finish();
  REQUIRE(r.ok());
  REQUIRE(r->tool_calls.size() == 2);
  CHECK(r->tool_calls[0].id == "a");
  CHECK(r->tool_calls[0].arguments_json == R"({"location":"Oslo","days":1})");
  CHECK(r->tool_calls[1].name == "news");
}

TEST_CASE("whole chat completions parse: text, tool call, long answer") {
  auto basic = parse_chat_completion(fixture("openai_chat_completion_basic_response.json"));
  REQUIRE(basic.ok());
  CHECK(basic->text == "Hello! How can I assist you today?");
  CHECK(basic->usage.total_tokens == 29);
  auto tool = parse_chat_completion(fixture("openai_chat_completion_tool_call_response.json"));
  REQUIRE(tool.ok());
  REQUIRE(tool->tool_calls.size() == 1);
  CHECK(tool->tool_calls[0].id == "call_abc123");
  CHECK(tool->tool_calls[0].name == "get_current_weather");
  CHECK(json::parse(tool->tool_calls[0].arguments_json)["location"] == "Boston, MA");
  CHECK(tool->finish_reason == "tool_calls");
  auto nano = parse_chat_completion(fixture("openai_chat_text_gpt41nano_nonstream.json"));
  REQUIRE(nano.ok());
  CHECK(nano->text.rfind("**Holiday Name:** Galaxy Day", 0) == 0);
  CHECK(nano->usage.completion_tokens == 363);
  CHECK_FALSE(parse_chat_completion("{\"choices\":[]}").ok());
  CHECK_FALSE(parse_chat_completion("<html>").ok());
}

TEST_CASE("Ollama native answers parse: NDJSON text, tool calls as objects, structured output") {
  auto text_stream = [](const std::string& body) {
    OllamaStreamAccumulator accumulator;
    std::optional<nadine::Error> failed;
    std::string forwarded;
    NdjsonParser parser([&](const std::string& line) {
      if (failed) return;
      auto t = accumulator.add_line(line);
      if (!t) failed = t.error();
      else forwarded += *t;
    });
    for (const auto& p : random_pieces(body, 21, 9)) parser.feed(p);
    parser.finish();
    return std::make_pair(failed ? nadine::Result<ChatResult>(*failed) : accumulator.finish(), forwarded);
  };
  auto [text, forwarded] = text_stream(fixture("ollama_api_chat_stream_text_docs.ndjson"));
  REQUIRE(text.ok());
  CHECK(forwarded == "The");
  CHECK(text->usage.prompt_tokens == 26);
  CHECK(text->usage.completion_tokens == 282);

  auto [tools, unused] = text_stream(fixture("ollama_api_chat_stream_tools.ndjson"));
  REQUIRE(tools.ok());
  REQUIRE(tools->tool_calls.size() == 1);
  CHECK(tools->tool_calls[0].name == "get_weather");
  CHECK(tools->tool_calls[0].arguments_json == R"({"city":"Tokyo"})");
  CHECK(tools->tool_calls[0].id == "call_0");
  CHECK(tools->finish_reason == "tool_calls");

  auto [failed, partial] = text_stream(fixture("ollama_stream_midstream_error_docs.ndjson"));
  REQUIRE_FALSE(failed.ok());
  CHECK_THAT(failed.error().message, Catch::Contains("an error was encountered while running the model"));
  CHECK(partial == " Yes.Ican");

  auto nostream = parse_ollama_chat_response(fixture("ollama_api_chat_nostream_tools_response.json"));
  REQUIRE(nostream.ok());
  CHECK(nostream->tool_calls.at(0).arguments_json == R"({"city":"Tokyo"})");
  auto structured = parse_ollama_chat_response(fixture("ollama_api_chat_structured_output_response.json"));
  REQUIRE(structured.ok());
  CHECK(json::parse(structured->text)["age"] == 22);
}

TEST_CASE("error envelopes parse into code, type, param and message") {
  const ApiError unsupported = parse_api_error(400, fixture("openai_error_400_unsupported_parameter.json"));
  CHECK(unsupported.code == "unsupported_parameter");
  CHECK(unsupported.param == "max_tokens");
  CHECK(unsupported.type == "invalid_request_error");
  const ApiError quota = parse_api_error(429, fixture("openai_error_429_insufficient_quota.json"));
  CHECK(quota.code == "insufficient_quota");
  const ApiError tokens = parse_api_error(429, fixture("openai_error_429_rate_limit_tokens.json"));
  CHECK(tokens.code == "rate_limit_exceeded");
  CHECK(tokens.type == "tokens");
  const ApiError tpm = parse_api_error(429, fixture("openai_error_429_rate_limit_tpm_2024.json"));
  CHECK_THAT(tpm.message, Catch::Contains("26.604s"));
  const ApiError ollama = parse_api_error(404, R"({"error":"model 'llama9' not found"})");
  CHECK(ollama.message == "model 'llama9' not found");
  const ApiError llamacpp = parse_api_error(400, R"({"error":{"code":400,"message":"bad","type":"invalid_request_error"}})");
  CHECK(llamacpp.code == "400");
  const ApiError text = parse_api_error(502, "Bad Gateway");
  CHECK(text.message == "Bad Gateway");
  CHECK(text.describe() == "HTTP 502: Bad Gateway");
}

TEST_CASE("a plain-text error body with invalid UTF-8 or a long text gives a valid UTF-8 message") {
  // Found by tests/fuzz (fuzz_openai_wire): the excerpt carried the server's bytes as they came,
  // and the message goes into a gRPC status and a log line.
  const ApiError bad = parse_api_error(502, "Bad \xff Gateway \xe9");
  CHECK(bad.message == "Bad \xEF\xBF\xBD Gateway \xEF\xBF\xBD");
  // 299 ASCII bytes then a 2-byte character: the 300-byte excerpt must not split it.
  const ApiError cut = parse_api_error(500, std::string(299, 'x') + "\xc3\xa9 and more");
  CHECK(cut.message == std::string(299, 'x'));
  CHECK(nadine::text::is_valid_utf8(cut.describe()));
}

TEST_CASE("numbers that do not fit their field fall back or are refused and are never converted blindly") {
  // Found by tests/fuzz (fuzz_openai_wire, UBSan): 1e30 converted to int is undefined behaviour.
  CHECK(parse_api_error(400, R"({"error":{"code":1e30,"message":"x"}})").code == "1e+30");
  CHECK(parse_api_error(400, R"({"error":{"code":400,"message":"x"}})").code == "400");
  ChatStreamAccumulator stream;
  REQUIRE(stream.add_event(R"({"choices":[{"delta":{"tool_calls":[{"index":1e30,"id":"c1","function":{"name":"weather","arguments":"{}"}}]}}],"usage":{"prompt_tokens":18446744073709551615,"completion_tokens":-1e300}})").ok());
  REQUIRE(stream.add_event(R"({"choices":[{"delta":{},"finish_reason":"tool_calls"}]})").ok());
  auto r = stream.finish();
  REQUIRE(r.ok());
  REQUIRE(r->tool_calls.size() == 1);
  CHECK(r->tool_calls[0].name == "weather");
  CHECK(r->usage.prompt_tokens == 0);
  CHECK(r->usage.completion_tokens == 0);
  auto huge = parse_embeddings_response(R"({"data":[{"embedding":[0.5,1e300]}],"model":"m"})");
  REQUIRE_FALSE(huge.ok());
  CHECK(huge.error().code == ErrorCode::kMalformed);
}

TEST_CASE("embeddings responses parse in index order") {
  auto r = parse_embeddings_response(fixture("openai_embeddings_response_trimmed.json"));
  REQUIRE(r.ok());
  REQUIRE(r->embeddings.size() == 2);
  CHECK(r->dimension == 5);
  CHECK(r->embeddings[0][0] == Approx(0.0057293195f));
  CHECK(r->embeddings[1][4] == Approx(-0.0035253682f));
  CHECK(r->model == "text-embedding-3-small");
  CHECK_FALSE(parse_embeddings_response(R"({"data":[{"embedding":[1,2]},{"embedding":[1]}]})").ok());
  auto body = json::parse(build_embeddings_body({{"a", "b"}, ""}, "text-embedding-3-small"));
  CHECK(body["input"] == json::array({"a", "b"}));
  CHECK(body["model"] == "text-embedding-3-small");
}

namespace {

ChatRequest weather_request() {
  ChatRequest request;
  request.messages = {{"system", "You are Nadine.", {}, "", ""},
                      {"system", "### KNOWLEDGE\nnone", {}, "", ""},
                      {"user", "Weather in Singapore?", {}, "", ""}};
  request.tools = {{"weather", "Current weather and a short forecast for a place",
                    R"({"type":"object","properties":{"location":{"type":"string"},"days":{"type":"integer"}},"required":["location","days"],"additionalProperties":false})",
                    true}};
  request.tool_choice = "auto";
  request.response_format = {"robot_reply", R"({"type":"object","properties":{"response":{"type":"string"}}})", true};
  request.sampling.temperature = 0.7;
  return request;
}

}  // namespace

TEST_CASE("the request body carries tools, tool_choice and the nested json_schema form") {
  WireOptions options;
  options.model = "gpt-4o-mini";
  options.max_tokens_param = "max_completion_tokens";
  options.default_max_tokens = 512;
  auto body = build_chat_body(weather_request(), options);
  REQUIRE(body.ok());
  const json j = json::parse(*body);
  CHECK(j["model"] == "gpt-4o-mini");
  CHECK(j["messages"].size() == 3);
  CHECK(j["tools"][0]["type"] == "function");
  CHECK(j["tools"][0]["function"]["name"] == "weather");
  CHECK(j["tools"][0]["function"]["strict"] == true);
  CHECK(j["tools"][0]["function"]["parameters"]["required"] == json::array({"location", "days"}));
  CHECK(j["tool_choice"] == "auto");
  CHECK(j["parallel_tool_calls"] == false);
  CHECK(j["response_format"]["type"] == "json_schema");
  CHECK(j["response_format"]["json_schema"]["name"] == "robot_reply");
  CHECK(j["response_format"]["json_schema"]["strict"] == true);
  CHECK(j["response_format"]["json_schema"]["schema"]["properties"]["response"]["type"] == "string");
  CHECK_FALSE(j["response_format"].contains("schema"));  // never the flat form
  CHECK(j["max_completion_tokens"] == 512);
  CHECK_FALSE(j.contains("max_tokens"));
  CHECK(j["temperature"] == 0.7);
  CHECK(j["stream"] == true);
  CHECK(j["stream_options"]["include_usage"] == true);
}

TEST_CASE("tool_choice forms, single system message, tool history, local-server options") {
  ChatRequest request = weather_request();
  request.tool_choice = "weather";
  request.messages.push_back({"assistant", "", {{"call_abc", "weather", R"({"location":"Singapore","days":1})"}}, "", ""});
  request.messages.push_back({"tool", "Singapore: 31 °C", {}, "call_abc", ""});
  WireOptions local;
  local.model = "llama3.2";
  local.single_system_message = true;
  local.send_tool_choice = false;
  local.schema_with_tools = false;
  local.default_max_tokens = 256;
  const json j = json::parse(build_chat_body(request, local).value());
  CHECK_FALSE(j.contains("tool_choice"));
  CHECK_FALSE(j.contains("response_format"));
  CHECK(j["max_tokens"] == 256);
  REQUIRE(j["messages"].size() == 4);
  CHECK(j["messages"][0]["content"] == "You are Nadine.\n\n### KNOWLEDGE\nnone");
  CHECK(j["messages"][2]["content"].is_null());
  CHECK(j["messages"][2]["tool_calls"][0]["id"] == "call_abc");
  CHECK(j["messages"][2]["tool_calls"][0]["function"]["arguments"] == R"({"location":"Singapore","days":1})");
  CHECK(j["messages"][3]["role"] == "tool");
  CHECK(j["messages"][3]["tool_call_id"] == "call_abc");

  WireOptions openai;
  const json named = json::parse(build_chat_body(request, openai).value());
  CHECK(named["tool_choice"] == json{{"type", "function"}, {"function", {{"name", "weather"}}}});
}

TEST_CASE("bad requests are refused before anything is sent") {
  ChatRequest bad_schema = weather_request();
  bad_schema.tools[0].parameters_json_schema = "{oops";
  CHECK(build_chat_body(bad_schema, {}).error().code == ErrorCode::kInvalidArgument);
  ChatRequest bad_name = weather_request();
  bad_name.tools[0].name = "get weather!";
  CHECK_FALSE(build_chat_body(bad_name, {}).ok());
  ChatRequest bad_role = weather_request();
  bad_role.messages[0].role = "developer";
  CHECK_FALSE(build_chat_body(bad_role, {}).ok());
  ChatRequest orphan = weather_request();
  orphan.messages.push_back({"tool", "result", {}, "", ""});
  CHECK_FALSE(build_chat_body(orphan, {}).ok());
}

TEST_CASE("the Ollama native body has argument objects, format, options and tool_name") {
  ChatRequest request = weather_request();
  request.messages.push_back({"assistant", "", {{"call_1", "weather", R"({"location":"Tokyo","days":1})"}}, "", ""});
  request.messages.push_back({"tool", "Tokyo: 20 °C", {}, "call_1", ""});
  request.sampling.max_tokens = 100;
  WireOptions options;
  options.model = "llama3.2";
  const json j = json::parse(build_ollama_chat_body(request, options).value());
  CHECK(j["messages"][3]["tool_calls"][0]["function"]["arguments"]["location"] == "Tokyo");
  CHECK(j["messages"][4]["tool_name"] == "weather");
  CHECK(j["format"]["type"] == "object");
  CHECK(j["options"]["num_predict"] == 100);
  CHECK(j["options"]["temperature"] == 0.7);
  CHECK(j["tools"][0]["function"]["name"] == "weather");
  // Same shape as the documented request fixture.
  const json documented = json::parse(fixture("ollama_api_chat_stream_tools_request.json"));
  CHECK(j["tools"][0].contains("type") == documented["tools"][0].contains("type"));
}

TEST_CASE("stop sequences reach the wire for the text ReAct fallback") {
  WireOptions options;
  auto request = weather_request();
  request.sampling.stop = {"\nObservation"};
  const json j = json::parse(build_chat_body(request, options).value());
  CHECK(j["stop"] == json::array({"\nObservation"}));
  const json plain = json::parse(build_chat_body(weather_request(), options).value());
  CHECK_FALSE(plain.contains("stop"));
}
