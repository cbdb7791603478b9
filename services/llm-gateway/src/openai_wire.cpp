#include "nadine/llm/openai_wire.h"

#include <nlohmann/json.hpp>

#include "nadine/text/utf8.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace nadine::llm {
namespace {

using nlohmann::json;

std::string string_or(const json& object, const char* key, const std::string& fallback = "") {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_string()) return fallback;
  return it->get<std::string>();
}

// A number that fits an int, else the fallback: converting 1e30 or 2^40 to int is undefined
// behaviour (found by tests/fuzz, fuzz_openai_wire, on a tool call's "index").
int int_or(const json& object, const char* key, int fallback = 0) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number()) return fallback;
  constexpr auto kMin = std::numeric_limits<int>::min(), kMax = std::numeric_limits<int>::max();
  if (it->is_number_unsigned()) {
    const auto v = it->get<std::uint64_t>();
    return v <= static_cast<std::uint64_t>(kMax) ? static_cast<int>(v) : fallback;
  }
  if (it->is_number_integer()) {
    const auto v = it->get<std::int64_t>();
    return v >= kMin && v <= kMax ? static_cast<int>(v) : fallback;
  }
  const double v = it->get<double>();
  return v >= kMin && v <= kMax ? static_cast<int>(v) : fallback;  // false for NaN
}

Result<json> parse_json(const std::string& text, const std::string& what) {
  json value = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (value.is_discarded()) return make_error(ErrorCode::kMalformed, what + " is not valid JSON");
  return value;
}

// Reads OpenAI-style usage; any object with prompt/completion counts counts as reported.
bool read_usage(const json& usage, Usage& out) {
  if (!usage.is_object()) return false;
  out.prompt_tokens = int_or(usage, "prompt_tokens");
  out.completion_tokens = int_or(usage, "completion_tokens");
  out.total_tokens = int_or(usage, "total_tokens", out.prompt_tokens + out.completion_tokens);
  out.reported = true;
  return true;
}

std::string normalise_arguments(std::string arguments) {
  // An empty argument string means "no arguments" (agent-llm.md §5).
  const bool blank = std::all_of(arguments.begin(), arguments.end(),
                                 [](char c) { return c == ' ' || c == '\n' || c == '\t' || c == '\r'; });
  return blank ? std::string("{}") : arguments;
}

std::vector<ChatMessage> merged_messages(const std::vector<ChatMessage>& messages, bool single_system) {
  if (!single_system) return messages;
  std::vector<ChatMessage> out;
  std::string system;
  for (const auto& m : messages) {
    if (m.role == "system") {
      if (!system.empty()) system += "\n\n";
      system += m.content;
    } else {
      out.push_back(m);
    }
  }
  if (!system.empty()) {
    ChatMessage first;
    first.role = "system";
    first.content = system;
    out.insert(out.begin(), first);
  }
  return out;
}

Result<json> schema_object(const std::string& text, const std::string& what) {
  if (text.empty()) return json{{"type", "object"}, {"properties", json::object()}};
  auto parsed = parse_json(text, what);
  if (!parsed) return make_error(ErrorCode::kInvalidArgument, parsed.error().message);
  if (!parsed->is_object()) return make_error(ErrorCode::kInvalidArgument, what + " must be a JSON object");
  return parsed;
}

Status check_roles(const std::vector<ChatMessage>& messages) {
  for (std::size_t i = 0; i < messages.size(); ++i) {
    const auto& role = messages[i].role;
    if (role != "system" && role != "user" && role != "assistant" && role != "tool") {
      return make_error(ErrorCode::kInvalidArgument,
                        "message " + std::to_string(i) + " has unknown role '" + role + "'");
    }
  }
  return {};
}

// The name of the call a tool message answers, for servers that key results by tool name.
std::string tool_name_for(const std::vector<ChatMessage>& messages, std::size_t tool_index) {
  const auto& msg = messages[tool_index];
  if (!msg.name.empty()) return msg.name;
  for (std::size_t i = tool_index; i-- > 0;) {
    for (const auto& call : messages[i].tool_calls) {
      if (call.id == msg.tool_call_id) return call.name;
    }
  }
  return "";
}

}  // namespace

bool valid_tool_name(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

std::string fallback_call_id(std::size_t index) { return "call_" + std::to_string(index); }

Result<std::string> build_chat_body(const ChatRequest& request, const WireOptions& options) {
  if (auto roles = check_roles(request.messages); !roles) return roles.error();
  json body;
  body["model"] = request.model.empty() ? options.model : request.model;
  json messages = json::array();
  for (const auto& m : merged_messages(request.messages, options.single_system_message)) {
    json out{{"role", m.role}};
    if (m.role == "assistant" && !m.tool_calls.empty()) {
      out["content"] = m.content.empty() ? json(nullptr) : json(m.content);
      json calls = json::array();
      for (std::size_t i = 0; i < m.tool_calls.size(); ++i) {
        const auto& call = m.tool_calls[i];
        calls.push_back({{"id", call.id.empty() ? fallback_call_id(i) : call.id},
                         {"type", "function"},
                         {"function", {{"name", call.name}, {"arguments", normalise_arguments(call.arguments_json)}}}});
      }
      out["tool_calls"] = calls;
    } else {
      out["content"] = m.content;
    }
    if (m.role == "tool") {
      if (m.tool_call_id.empty()) return make_error(ErrorCode::kInvalidArgument, "a tool message needs its tool_call_id");
      out["tool_call_id"] = m.tool_call_id;
    } else if (!m.name.empty()) {
      out["name"] = m.name;
    }
    messages.push_back(std::move(out));
  }
  body["messages"] = std::move(messages);

  if (!request.tools.empty()) {
    json tools = json::array();
    for (const auto& tool : request.tools) {
      if (!valid_tool_name(tool.name)) {
        return make_error(ErrorCode::kInvalidArgument, "tool name '" + tool.name + "' is not [a-zA-Z0-9_-]{1,64}");
      }
      auto parameters = schema_object(tool.parameters_json_schema, "the parameters of tool " + tool.name);
      if (!parameters) return parameters.error();
      json function{{"name", tool.name}, {"parameters", *parameters}};
      if (!tool.description.empty()) function["description"] = tool.description;
      if (tool.strict) function["strict"] = true;
      tools.push_back({{"type", "function"}, {"function", std::move(function)}});
    }
    if (tools.size() > 128) return make_error(ErrorCode::kInvalidArgument, "more than 128 tools");
    body["tools"] = std::move(tools);
    if (options.send_tool_choice && !request.tool_choice.empty()) {
      const auto& choice = request.tool_choice;
      if (choice == "auto" || choice == "none" || choice == "required") {
        body["tool_choice"] = choice;
      } else {
        body["tool_choice"] = {{"type", "function"}, {"function", {{"name", choice}}}};
      }
    }
    if (options.send_parallel_tool_calls) body["parallel_tool_calls"] = options.parallel_tool_calls;
  }

  const auto& format = request.response_format;
  if (!format.json_schema.empty() && (request.tools.empty() || options.schema_with_tools)) {
    auto schema = schema_object(format.json_schema, "the response schema");
    if (!schema) return schema.error();
    // Always the nested form: llama.cpp reads only response_format.json_schema.schema (§4.3).
    json nested{{"name", format.name.empty() ? std::string("response") : format.name}, {"schema", *schema}};
    if (format.strict) nested["strict"] = true;
    body["response_format"] = {{"type", "json_schema"}, {"json_schema", std::move(nested)}};
  }

  const auto& s = request.sampling;
  if (s.temperature) body["temperature"] = *s.temperature;
  if (s.top_p) body["top_p"] = *s.top_p;
  if (s.seed) body["seed"] = *s.seed;
  const int max_tokens = s.max_tokens ? *s.max_tokens : options.default_max_tokens;
  if (max_tokens > 0) body[options.max_tokens_param] = max_tokens;
  if (!s.stop.empty()) body["stop"] = s.stop;

  body["stream"] = options.stream;
  if (options.stream && options.include_usage) body["stream_options"] = {{"include_usage", true}};
  return body.dump();
}

Result<std::string> build_ollama_chat_body(const ChatRequest& request, const WireOptions& options) {
  if (auto roles = check_roles(request.messages); !roles) return roles.error();
  json body;
  body["model"] = request.model.empty() ? options.model : request.model;
  json messages = json::array();
  const auto merged = merged_messages(request.messages, options.single_system_message);
  for (std::size_t i = 0; i < merged.size(); ++i) {
    const auto& m = merged[i];
    json out{{"role", m.role}, {"content", m.content}};
    if (!m.tool_calls.empty()) {
      json calls = json::array();
      for (const auto& call : m.tool_calls) {
        json arguments = json::parse(normalise_arguments(call.arguments_json), nullptr, false);
        if (arguments.is_discarded()) arguments = json::object();
        calls.push_back({{"function", {{"name", call.name}, {"arguments", arguments}}}});
      }
      out["tool_calls"] = calls;
    }
    if (m.role == "tool") {
      const std::string name = tool_name_for(merged, i);
      if (!name.empty()) out["tool_name"] = name;
    }
    messages.push_back(std::move(out));
  }
  body["messages"] = std::move(messages);
  if (!request.tools.empty()) {
    json tools = json::array();
    for (const auto& tool : request.tools) {
      if (!valid_tool_name(tool.name)) {
        return make_error(ErrorCode::kInvalidArgument, "tool name '" + tool.name + "' is not [a-zA-Z0-9_-]{1,64}");
      }
      auto parameters = schema_object(tool.parameters_json_schema, "the parameters of tool " + tool.name);
      if (!parameters) return parameters.error();
      tools.push_back({{"type", "function"},
                       {"function", {{"name", tool.name}, {"description", tool.description}, {"parameters", *parameters}}}});
    }
    body["tools"] = std::move(tools);
  }
  if (!request.response_format.json_schema.empty() && (request.tools.empty() || options.schema_with_tools)) {
    auto schema = schema_object(request.response_format.json_schema, "the response schema");
    if (!schema) return schema.error();
    body["format"] = *schema;
  }
  json sampling = json::object();
  const auto& s = request.sampling;
  if (s.temperature) sampling["temperature"] = *s.temperature;
  if (s.top_p) sampling["top_p"] = *s.top_p;
  if (s.seed) sampling["seed"] = *s.seed;
  const int max_tokens = s.max_tokens ? *s.max_tokens : options.default_max_tokens;
  if (max_tokens > 0) sampling["num_predict"] = max_tokens;
  if (!s.stop.empty()) sampling["stop"] = s.stop;
  if (!sampling.empty()) body["options"] = std::move(sampling);
  body["stream"] = options.stream;
  return body.dump();
}

// --- streamed chat completions ---

Result<std::string> ChatStreamAccumulator::add_event(const std::string& data) {
  if (data == "[DONE]") {
    saw_done_ = true;
    return std::string();
  }
  auto parsed = parse_json(data, "a stream chunk");
  if (!parsed) return parsed.error();
  const json& chunk = *parsed;
  if (!chunk.is_object()) return make_error(ErrorCode::kMalformed, "a stream chunk is not a JSON object");
  if (const auto err = chunk.find("error"); err != chunk.end() && !err->is_null()) {
    const ApiError api = parse_api_error(200, data);
    return make_error(ErrorCode::kUnavailable, "the server ended the stream with an error: " + api.describe());
  }
  if (model_.empty()) model_ = string_or(chunk, "model");
  if (const auto usage = chunk.find("usage"); usage != chunk.end() && usage->is_object()) read_usage(*usage, usage_);

  const auto choices = chunk.find("choices");
  if (choices == chunk.end() || !choices->is_array() || choices->empty()) return std::string();
  const json& choice = (*choices)[0];
  if (!choice.is_object()) return std::string();
  std::string forwarded;
  if (const auto delta = choice.find("delta"); delta != choice.end() && delta->is_object()) {
    const std::string content = string_or(*delta, "content");
    if (!content.empty()) {
      text_ += content;
      forwarded = content;
    }
    reasoning_ += string_or(*delta, "reasoning_content");
    reasoning_ += string_or(*delta, "reasoning");
    if (const auto calls = delta->find("tool_calls"); calls != delta->end() && calls->is_array()) {
      for (std::size_t pos = 0; pos < calls->size(); ++pos) {
        const json& fragment = (*calls)[pos];
        if (!fragment.is_object()) continue;
        const int index = int_or(fragment, "index", static_cast<int>(pos));
        auto it = std::find_if(calls_.begin(), calls_.end(), [&](const PartialCall& c) { return c.index == index; });
        if (it == calls_.end()) {
          PartialCall fresh;
          fresh.index = index;
          it = calls_.insert(std::upper_bound(calls_.begin(), calls_.end(), index,
                                              [](int i, const PartialCall& c) { return i < c.index; }),
                             fresh);
        }
        const std::string id = string_or(fragment, "id");
        if (!id.empty() && it->id.empty()) it->id = id;  // never overwrite with "" (Qwen)
        if (const auto function = fragment.find("function"); function != fragment.end() && function->is_object()) {
          const std::string name = string_or(*function, "name");
          if (it->name.empty() && !name.empty()) it->name = name;
          it->arguments += string_or(*function, "arguments");
        }
      }
    }
  }
  const std::string finish = string_or(choice, "finish_reason");
  if (!finish.empty()) finish_reason_ = finish;
  return forwarded;
}

Result<ChatResult> ChatStreamAccumulator::finish() const {
  if (!saw_done_ && finish_reason_.empty()) {
    return make_error(ErrorCode::kUnavailable, "the stream was cut before it finished (no finish_reason, no [DONE])");
  }
  ChatResult result;
  result.text = text_;
  result.reasoning = reasoning_;
  result.usage = usage_;
  result.model = model_;
  for (std::size_t i = 0; i < calls_.size(); ++i) {
    const auto& partial = calls_[i];
    if (partial.name.empty()) {
      return make_error(ErrorCode::kMalformed, "tool call " + std::to_string(partial.index) + " arrived without a name");
    }
    result.tool_calls.push_back(
        {partial.id.empty() ? fallback_call_id(i) : partial.id, partial.name, normalise_arguments(partial.arguments)});
  }
  // Tool calls are authoritative whatever finish_reason says (§4.2).
  result.finish_reason = !result.tool_calls.empty() ? "tool_calls" : (finish_reason_.empty() ? "stop" : finish_reason_);
  return result;
}

// --- Ollama native ---

namespace {

void read_ollama_message(const json& message, std::string& text, std::string& reasoning,
                         std::vector<ToolCall>& calls, std::string* forwarded) {
  if (!message.is_object()) return;
  const std::string content = string_or(message, "content");
  text += content;
  if (forwarded) *forwarded += content;
  reasoning += string_or(message, "thinking");
  if (const auto tool_calls = message.find("tool_calls"); tool_calls != message.end() && tool_calls->is_array()) {
    for (const auto& call : *tool_calls) {
      const auto function = call.find("function");
      if (function == call.end() || !function->is_object()) continue;
      ToolCall out;
      out.id = string_or(call, "id");
      if (out.id.empty()) out.id = fallback_call_id(calls.size());
      out.name = string_or(*function, "name");
      const auto arguments = function->find("arguments");
      if (arguments == function->end() || arguments->is_null()) {
        out.arguments_json = "{}";
      } else if (arguments->is_string()) {
        out.arguments_json = normalise_arguments(arguments->get<std::string>());
      } else {
        out.arguments_json = arguments->dump();  // Ollama sends an object, not a string
      }
      calls.push_back(std::move(out));
    }
  }
}

void read_ollama_usage(const json& object, Usage& usage) {
  if (!object.contains("prompt_eval_count") && !object.contains("eval_count")) return;
  usage.prompt_tokens = int_or(object, "prompt_eval_count");
  usage.completion_tokens = int_or(object, "eval_count");
  usage.total_tokens = usage.prompt_tokens + usage.completion_tokens;
  usage.reported = true;
}

}  // namespace

Result<std::string> OllamaStreamAccumulator::add_line(const std::string& line) {
  auto parsed = parse_json(line, "a stream line");
  if (!parsed) return parsed.error();
  const json& object = *parsed;
  if (!object.is_object()) return make_error(ErrorCode::kMalformed, "a stream line is not a JSON object");
  if (const auto err = object.find("error"); err != object.end() && !err->is_null()) {
    return make_error(ErrorCode::kUnavailable,
                      "the server ended the stream with an error: " + parse_api_error(200, line).describe());
  }
  if (model_.empty()) model_ = string_or(object, "model");
  std::string forwarded;
  if (const auto message = object.find("message"); message != object.end()) {
    read_ollama_message(*message, text_, reasoning_, calls_, &forwarded);
  }
  // /api/generate streams carry the text in "response".
  const std::string response = string_or(object, "response");
  text_ += response;
  forwarded += response;
  if (object.value("done", false)) {
    done_ = true;
    finish_reason_ = string_or(object, "done_reason", "stop");
    read_ollama_usage(object, usage_);
  }
  return forwarded;
}

Result<ChatResult> OllamaStreamAccumulator::finish() const {
  if (!done_) return make_error(ErrorCode::kUnavailable, "the stream was cut before its \"done\": true line");
  ChatResult result;
  result.text = text_;
  result.reasoning = reasoning_;
  result.tool_calls = calls_;
  result.usage = usage_;
  result.model = model_;
  result.finish_reason = calls_.empty() ? finish_reason_ : "tool_calls";
  return result;
}

Result<ChatResult> parse_ollama_chat_response(const std::string& body) {
  OllamaStreamAccumulator accumulator;
  auto line = accumulator.add_line(body);
  if (!line) return line.error();
  return accumulator.finish();
}

Result<ChatResult> parse_chat_completion(const std::string& body) {
  auto parsed = parse_json(body, "the chat completion");
  if (!parsed) return parsed.error();
  const json& object = *parsed;
  if (!object.is_object()) return make_error(ErrorCode::kMalformed, "the chat completion is not a JSON object");
  if (const auto err = object.find("error"); err != object.end() && !err->is_null()) {
    return make_error(ErrorCode::kUnavailable, parse_api_error(200, body).describe());
  }
  const auto choices = object.find("choices");
  if (choices == object.end() || !choices->is_array() || choices->empty() || !(*choices)[0].is_object()) {
    return make_error(ErrorCode::kMalformed, "the chat completion has no choices");
  }
  const json& choice = (*choices)[0];
  const auto message = choice.find("message");
  if (message == choice.end() || !message->is_object()) {
    return make_error(ErrorCode::kMalformed, "the chat completion's choice has no message");
  }
  ChatResult result;
  result.model = string_or(object, "model");
  result.text = string_or(*message, "content");
  result.reasoning = string_or(*message, "reasoning_content") + string_or(*message, "reasoning");
  if (const auto calls = message->find("tool_calls"); calls != message->end() && calls->is_array()) {
    for (std::size_t i = 0; i < calls->size(); ++i) {
      const json& call = (*calls)[i];
      const auto function = call.find("function");
      if (function == call.end() || !function->is_object()) {
        return make_error(ErrorCode::kMalformed, "tool call " + std::to_string(i) + " has no function");
      }
      ToolCall out;
      out.id = string_or(call, "id");
      if (out.id.empty()) out.id = fallback_call_id(i);
      out.name = string_or(*function, "name");
      const auto arguments = function->find("arguments");
      if (arguments != function->end() && arguments->is_object()) {
        out.arguments_json = arguments->dump();
      } else {
        out.arguments_json = normalise_arguments(string_or(*function, "arguments"));
      }
      if (out.name.empty()) return make_error(ErrorCode::kMalformed, "tool call " + std::to_string(i) + " has no name");
      result.tool_calls.push_back(std::move(out));
    }
  }
  if (const auto usage = object.find("usage"); usage != object.end()) read_usage(*usage, result.usage);
  const std::string finish = string_or(choice, "finish_reason", "stop");
  result.finish_reason = result.tool_calls.empty() ? finish : "tool_calls";
  return result;
}

// --- errors ---

std::string ApiError::describe() const {
  std::string out = "HTTP " + std::to_string(http_status);
  if (!code.empty()) out += " " + code;
  else if (!type.empty()) out += " " + type;
  if (!param.empty()) out += " (param " + param + ")";
  if (!message.empty()) out += ": " + message;
  return out;
}

ApiError parse_api_error(int http_status, const std::string& body) {
  ApiError error;
  error.http_status = http_status;
  const json parsed = json::parse(body, nullptr, false);
  if (!parsed.is_discarded() && parsed.is_object() && parsed.contains("error")) {
    const json& e = parsed["error"];
    if (e.is_string()) {
      error.message = e.get<std::string>();
    } else if (e.is_object()) {
      error.message = string_or(e, "message");
      error.type = string_or(e, "type");
      error.param = string_or(e, "param");
      if (e.contains("code")) {
        const json& code = e["code"];
        if (code.is_string()) error.code = code.get<std::string>();
        else if (code.is_number()) error.code = code.dump();  // llama.cpp: numeric code (any size)
      }
    }
    return error;
  }
  // Plain text (proxies, GDELT-like servers): keep a bounded excerpt, cut on a character boundary
  // and repaired, since it ends up in a gRPC status and a log line (found by tests/fuzz).
  error.message = text::repair_utf8(text::truncate_utf8(body, 300));
  return error;
}

// --- embeddings ---

std::string build_embeddings_body(const EmbedRequest& request, const std::string& model) {
  json body{{"model", request.model.empty() ? model : request.model},
            {"input", request.inputs},
            {"encoding_format", "float"}};
  return body.dump();
}

Result<EmbedResult> parse_embeddings_response(const std::string& body) {
  auto parsed = parse_json(body, "the embeddings response");
  if (!parsed) return parsed.error();
  const json& object = *parsed;
  const auto data = object.find("data");
  if (!object.is_object() || data == object.end() || !data->is_array()) {
    return make_error(ErrorCode::kMalformed, "the embeddings response has no data array");
  }
  EmbedResult result;
  result.model = string_or(object, "model");
  std::vector<std::pair<int, std::vector<float>>> indexed;
  for (std::size_t i = 0; i < data->size(); ++i) {
    const json& item = (*data)[i];
    const auto vector = item.find("embedding");
    if (!item.is_object() || vector == item.end() || !vector->is_array()) {
      return make_error(ErrorCode::kMalformed, "embedding " + std::to_string(i) + " is not a float array");
    }
    std::vector<float> values;
    values.reserve(vector->size());
    for (const auto& v : *vector) {
      if (!v.is_number()) return make_error(ErrorCode::kMalformed, "embedding " + std::to_string(i) + " holds a non-number");
      const double value = v.get<double>();
      if (!(std::fabs(value) <= std::numeric_limits<float>::max())) {
        return make_error(ErrorCode::kMalformed, "embedding " + std::to_string(i) + " holds a value outside float range");
      }
      values.push_back(static_cast<float>(value));
    }
    indexed.emplace_back(int_or(item, "index", static_cast<int>(i)), std::move(values));
  }
  std::stable_sort(indexed.begin(), indexed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [index, values] : indexed) {
    if (result.dimension == 0) result.dimension = static_cast<int>(values.size());
    if (static_cast<int>(values.size()) != result.dimension) {
      return make_error(ErrorCode::kMalformed, "embeddings of different dimensions in one response");
    }
    result.embeddings.push_back(std::move(values));
  }
  return result;
}

}  // namespace nadine::llm
