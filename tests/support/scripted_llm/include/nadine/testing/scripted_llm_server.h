#pragma once
// A scripted OpenAI-compatible HTTP server on 127.0.0.1 for tests, demos and benchmarks. A test
// queues the replies it wants (JSON, SSE streams cut into chosen pieces, HTTP errors with headers
// such as Retry-After, delays, cut or failing streams) and reads back every request it received.
// When the queue is empty the default reply answers (a 500 error unless set_default was called),
// except for /v1/embeddings, which then gets 8 deterministic floats per input.
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "nadine/common/result.h"

namespace nadine::testing {

struct ScriptedReply {
  int status = 200;
  std::map<std::string, std::string> headers;
  std::string content_type = "application/json";
  std::vector<std::string> pieces;  // the body, written and flushed one piece at a time
  int first_delay_ms = 0;           // wait before the first piece (a slow first token)
  int piece_delay_ms = 0;           // wait between pieces
  bool cut_connection = false;      // after the pieces, drop the connection without ending the body
  bool hold_open = false;           // after the pieces, keep writing SSE comments until the client leaves
  std::string path;                 // "" = any path; else only a request to this path takes it

  // A whole JSON body.
  static ScriptedReply json(int status, std::string body, std::map<std::string, std::string> headers = {});
  // The OpenAI error envelope.
  static ScriptedReply error(int status, const std::string& code, const std::string& type, const std::string& message,
                             std::map<std::string, std::string> headers = {});
  // An SSE body from `data:` payloads (each framed as "data: X\n\n"), optionally ending in [DONE],
  // cut into pieces of `piece_bytes` (0 = one piece per event).
  static ScriptedReply sse_events(const std::vector<std::string>& payloads, bool with_done = true,
                                  std::size_t piece_bytes = 0);
  // A raw stream body (an SSE or NDJSON fixture) cut into pieces of `piece_bytes`.
  static ScriptedReply raw_stream(const std::string& body, std::size_t piece_bytes,
                                  const std::string& content_type = "text/event-stream");
  // A chat.completion.chunk stream that says `deltas` one by one, then finish_reason "stop", a
  // usage chunk and [DONE].
  static ScriptedReply text_stream(const std::vector<std::string>& deltas, const std::string& model = "scripted-model");
  // A stream that asks for one tool call, its arguments cut into `argument_pieces`.
  static ScriptedReply tool_call_stream(const std::string& call_id, const std::string& name,
                                        const std::vector<std::string>& argument_pieces,
                                        const std::string& model = "scripted-model");
};

struct RecordedRequest {
  std::string method;
  std::string path;
  std::map<std::string, std::string> headers;  // names lower-cased
  std::string body;
};

class ScriptedLlmServer {
 public:
  // Binds host:port (port 0 = chosen by the OS) and starts serving on its own threads.
  static Result<std::unique_ptr<ScriptedLlmServer>> start(const std::string& host = "127.0.0.1", int port = 0);
  ~ScriptedLlmServer();
  ScriptedLlmServer(const ScriptedLlmServer&) = delete;
  ScriptedLlmServer& operator=(const ScriptedLlmServer&) = delete;

  int port() const { return port_; }
  std::string base_url() const;  // http://127.0.0.1:<port>

  void enqueue(ScriptedReply reply);
  void set_default(ScriptedReply reply);
  std::size_t queued() const;

  std::vector<RecordedRequest> requests() const;
  // Waits (bounded) until at least `count` requests arrived.
  bool wait_for_requests(std::size_t count, std::chrono::milliseconds timeout) const;
  // Streams whose client went away before the reply was fully written.
  std::size_t aborted_streams() const;
  bool wait_for_aborted_streams(std::size_t count, std::chrono::milliseconds timeout) const;

  void stop();

 private:
  struct Impl;
  ScriptedLlmServer();
  std::unique_ptr<Impl> impl_;
  int port_ = 0;
};

}  // namespace nadine::testing
