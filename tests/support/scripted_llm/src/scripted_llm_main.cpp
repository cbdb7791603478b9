// nadine-scripted-llm: the scripted OpenAI-compatible server as a program, for demos and
// benchmarks. Without --script it answers every request with one streamed reply.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "nadine/common/lifecycle.h"
#include "nadine/testing/scripted_llm_server.h"

namespace {

using nadine::testing::ScriptedReply;
using nlohmann::json;

void usage() {
  std::cerr << "usage: nadine-scripted-llm [--host 127.0.0.1] [--port 0] [--reply TEXT] [--first-token-ms N]\n"
               "                           [--piece-ms N] [--script FILE]\n"
               "  Without --script every request gets TEXT streamed word by word as chat.completion.chunk SSE.\n"
               "  --script FILE: {\"replies\": [R, ...], \"default\": R}, each R one of\n"
               "     {\"text\": \"...\"}  {\"tool_call\": {\"id\",\"name\",\"arguments\"}}  {\"status\": 429,\n"
               "     \"json\": {...}, \"headers\": {...}}  {\"stream_file\": \"x.sse\", \"piece_bytes\": 7}\n"
               "     plus optional \"first_delay_ms\", \"piece_delay_ms\", \"cut_connection\", \"path\".\n";
}

std::vector<std::string> words_of(const std::string& text) {
  std::vector<std::string> out;
  std::string current;
  for (char c : text) {
    current.push_back(c);
    if (c == ' ') {
      out.push_back(current);
      current.clear();
    }
  }
  if (!current.empty()) out.push_back(current);
  return out;
}

ScriptedReply reply_from(const json& spec) {
  ScriptedReply reply;
  if (spec.contains("text")) {
    reply = ScriptedReply::text_stream(words_of(spec.at("text").get<std::string>()));
  } else if (spec.contains("tool_call")) {
    const json& call = spec.at("tool_call");
    reply = ScriptedReply::tool_call_stream(call.value("id", "call_scripted"), call.at("name").get<std::string>(),
                                            {call.value("arguments", std::string("{}"))});
  } else if (spec.contains("stream_file")) {
    std::ifstream in(spec.at("stream_file").get<std::string>(), std::ios::binary);
    if (!in) throw std::runtime_error("cannot read " + spec.at("stream_file").get<std::string>());
    std::stringstream body;
    body << in.rdbuf();
    const std::string name = spec.at("stream_file").get<std::string>();
    const bool ndjson = name.size() > 7 && name.substr(name.size() - 7) == ".ndjson";
    reply = ScriptedReply::raw_stream(body.str(), spec.value("piece_bytes", std::size_t{64}),
                                      ndjson ? "application/x-ndjson" : "text/event-stream");
  } else {
    reply = ScriptedReply::json(spec.value("status", 200), spec.value("json", json::object()).dump());
  }
  if (spec.contains("status")) reply.status = spec.at("status").get<int>();
  for (const auto& [name, value] : spec.value("headers", json::object()).items()) reply.headers[name] = value.get<std::string>();
  reply.first_delay_ms = spec.value("first_delay_ms", reply.first_delay_ms);
  reply.piece_delay_ms = spec.value("piece_delay_ms", reply.piece_delay_ms);
  reply.cut_connection = spec.value("cut_connection", false);
  reply.path = spec.value("path", std::string());
  return reply;
}

}  // namespace

int main(int argc, char** argv) {
  std::string host = "127.0.0.1", text = "Hello! I am the scripted server, answering every chat the same way.", script;
  int port = 0, first_ms = 0, piece_ms = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        usage();
        std::exit(2);
      }
      return argv[++i];
    };
    try {
      if (arg == "--host") host = value();
      else if (arg == "--port") port = std::stoi(value());
      else if (arg == "--reply") text = value();
      else if (arg == "--first-token-ms") first_ms = std::stoi(value());
      else if (arg == "--piece-ms") piece_ms = std::stoi(value());
      else if (arg == "--script") script = value();
      else if (arg == "-h" || arg == "--help") {
        usage();
        return 0;
      } else {
        std::cerr << "unknown argument " << arg << "\n";
        usage();
        return 2;
      }
    } catch (const std::exception&) {
      std::cerr << "bad value for " << arg << "\n";
      return 2;
    }
  }
  auto server = nadine::testing::ScriptedLlmServer::start(host, port);
  if (!server) {
    std::cerr << server.error().describe() << "\n";
    return 1;
  }
  try {
    if (script.empty()) {
      ScriptedReply reply = ScriptedReply::text_stream(words_of(text));
      reply.first_delay_ms = first_ms;
      reply.piece_delay_ms = piece_ms;
      (*server)->set_default(reply);
    } else {
      std::ifstream in(script);
      if (!in) throw std::runtime_error("cannot read " + script);
      const json spec = json::parse(in);
      for (const auto& r : spec.value("replies", json::array())) (*server)->enqueue(reply_from(r));
      if (spec.contains("default")) (*server)->set_default(reply_from(spec.at("default")));
    }
  } catch (const std::exception& e) {
    std::cerr << "script: " << e.what() << "\n";
    return 2;
  }
  std::cout << "nadine-scripted-llm listening on " << (*server)->base_url() << std::endl;
  nadine::install_stop_handlers();
  while (!nadine::wait_for_stop(std::chrono::milliseconds(500))) {
  }
  (*server)->stop();
  std::cout << "served " << (*server)->requests().size() << " requests" << std::endl;
  return 0;
}
