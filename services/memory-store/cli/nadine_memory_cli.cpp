// nadine-memory: the `nadine memory ...` subcommands. Works on the data dir directly (the library)
// or, with --server ADDR, against a running memory-store over gRPC.
#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <set>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "memory.grpc.pb.h"
#include "nadine/common/config.h"
#include "nadine/common/robot_config.h"
#include "nadine/common/log.h"
#include "nadine/memory/document_text.h"
#include "nadine/memory/memory_store.h"
#include "nadine/rpc/grpc_server.h"

using namespace nadine::memory;
namespace fs = std::filesystem;
namespace v1 = nadine::memory::v1;

namespace {

constexpr const char* kUsage = R"(usage: nadine-memory [--config FILE] [--data-dir DIR | --server ADDR] COMMAND ...
  ingest PATH                 knowledge documents (.md .markdown .txt .html .htm; a folder is walked)
  search QUERY [--user U] [--k N] [--json]
  list USER [--limit N]       a user's episodic segments
  export USER                 JSON of everything kept about a person (direct mode)
  forget USER                 delete every trace of a person
  stats
Which memory: --server ADDR talks to that memory-store over gRPC; --data-dir DIR opens that
folder directly. With neither, the running memory-store at memory.listen of the config
(127.0.0.1:50053 by default) when one answers, else memory.data_dir opened directly, resolved
as the memory-store resolves it: relative to robot.data_dir (the repository's var/ for
configs/default.yaml). --config FILE: default $NADINE_CONFIG, else configs/default.yaml.
)";

struct Options {
  std::string config_file;
  std::string data_dir;
  std::string server;
  std::string user;
  int k = 0;
  int limit = 100;
  bool json = false;
  std::vector<std::string> positional;
};

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool is_document(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext == ".md" || ext == ".markdown" || ext == ".txt" || ext == ".html" || ext == ".htm";
}

std::vector<fs::path> collect_documents(const fs::path& root) {
  std::vector<fs::path> files;
  if (fs::is_regular_file(root)) {
    files.push_back(root);
  } else if (fs::is_directory(root)) {
    for (const auto& e : fs::recursive_directory_iterator(root))
      if (e.is_regular_file() && is_document(e.path())) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

void progress(std::size_t done, std::size_t total, const std::string& label) {
  const int width = 30;
  const int filled = total ? static_cast<int>(width * done / total) : width;
  if (isatty(STDERR_FILENO)) {
    std::fprintf(stderr, "\r[%s%s] %zu/%zu %-40.40s", std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), done, total, label.c_str());
    if (done == total) std::fprintf(stderr, "\n");
  } else {
    std::fprintf(stderr, "[%zu/%zu] %s\n", done, total, label.c_str());
  }
  std::fflush(stderr);
}

void print_passages(const char* heading, const std::vector<Passage>& list) {
  if (list.empty()) return;
  std::cout << heading << ":\n";
  int rank = 1;
  for (const auto& p : list) {
    std::cout << "  " << rank++ << ". [" << p.memory_id << "] score " << p.score << " (" << p.lists() << ") " << p.source
              << "\n     " << p.text.substr(0, 300) << (p.text.size() > 300 ? "..." : "") << "\n";
  }
}

nlohmann::json passage_json(const Passage& p) {
  return {{"id", p.memory_id},        {"kind", p.kind == MemoryKind::kKnowledge ? "knowledge" : "episodic"},
          {"score", p.score},         {"lists", p.lists()},
          {"source", p.source},       {"user_id", p.user_id},
          {"start_ns", p.first_stamp_ns}, {"end_ns", p.last_stamp_ns},
          {"turn_ids", p.turn_ids},   {"text", p.text}};
}

// ---- direct mode ----

int run_direct(const Options& o, MemoryConfig config) {
  if (!o.data_dir.empty()) config.data_dir = o.data_dir;
  config.flush_sessions_on_close = false;  // a CLI must not close the live robot's sessions
  auto opened = MemoryStore::open(config);
  if (!opened) {
    std::cerr << "nadine-memory: " << opened.error().describe() << "\n";
    return 1;
  }
  auto& store = **opened;
  const std::string& cmd = o.positional[0];
  if (cmd == "ingest") {
    if (o.positional.size() < 2) return std::cerr << kUsage, 2;
    const auto files = collect_documents(o.positional[1]);
    if (files.empty()) {
      std::cerr << "nadine-memory: no documents at " << o.positional[1] << "\n";
      return 1;
    }
    int chunks = 0, changed = 0, unchanged = 0, failed = 0;
    for (std::size_t i = 0; i < files.size(); ++i) {
      progress(i, files.size(), files[i].filename().string());
      const std::string content = read_file(files[i]);
      auto r = store.ingest_document({files[i].filename().string(), document_to_text(files[i].string(), content),
                                      mime_type_for(files[i].string())});
      if (!r) {
        std::cerr << "\n" << files[i] << ": " << r.error().message << "\n";
        ++failed;
        continue;
      }
      chunks += r->chunks;
      changed += r->documents;
      unchanged += r->unchanged;
    }
    progress(files.size(), files.size(), "done");
    std::cout << changed << " documents ingested (" << chunks << " chunks), " << unchanged << " unchanged, " << failed
              << " failed\n";
    return failed ? 1 : 0;
  }
  if (cmd == "search") {
    if (o.positional.size() < 2) return std::cerr << kUsage, 2;
    RetrieveRequest req;
    req.query = o.positional[1];
    req.user_id = o.user;
    req.k = o.k;
    auto r = store.retrieve(req);
    if (!r) return std::cerr << "nadine-memory: " << r.error().describe() << "\n", 1;
    if (o.json) {
      nlohmann::json j = {{"knowledge", nlohmann::json::array()}, {"episodic", nlohmann::json::array()}, {"degraded", r->degraded}};
      for (const auto& p : r->knowledge) j["knowledge"].push_back(passage_json(p));
      for (const auto& p : r->episodic) j["episodic"].push_back(passage_json(p));
      std::cout << j.dump(2) << "\n";
    } else {
      print_passages("knowledge", r->knowledge);
      print_passages("episodic", r->episodic);
      if (r->knowledge.empty() && r->episodic.empty()) std::cout << "nothing found\n";
    }
    return 0;
  }
  if (cmd == "list") {
    if (o.positional.size() < 2) return std::cerr << kUsage, 2;
    auto r = store.list_memories(o.positional[1], o.limit, 0);
    if (!r) return std::cerr << "nadine-memory: " << r.error().describe() << "\n", 1;
    std::cout << r->total << " memories of " << o.positional[1] << "\n";
    for (const auto& s : r->segments)
      std::cout << "[" << s.memory_id << "] " << s.kind << " session " << s.session_id << ", " << s.turn_ids.size()
                << " turns\n" << s.text << "\n\n";
    return 0;
  }
  if (cmd == "export") {
    if (o.positional.size() < 2) return std::cerr << kUsage, 2;
    auto r = store.export_user(o.positional[1]);
    if (!r) return std::cerr << "nadine-memory: " << r.error().describe() << "\n", 1;
    std::cout << *r << "\n";
    return 0;
  }
  if (cmd == "forget") {
    if (o.positional.size() < 2) return std::cerr << kUsage, 2;
    auto r = store.forget_user(o.positional[1]);
    if (!r) return std::cerr << "nadine-memory: " << r.error().describe() << "\n", 1;
    std::cout << "forgot " << o.positional[1] << ": " << r->turns_deleted << " turns, " << r->segments_deleted
              << " memories, " << r->files_deleted << " index files\n";
    return 0;
  }
  if (cmd == "stats") {
    auto s = store.stats();
    if (!s) return std::cerr << "nadine-memory: " << s.error().describe() << "\n", 1;
    nlohmann::json j = {{"users", s->users},           {"sessions", s->sessions},
                        {"turns", s->turns},           {"segments", s->segments},
                        {"knowledge_chunks", s->knowledge_chunks}, {"documents", s->documents},
                        {"embedder", s->embedder},     {"dimension", s->dimension},
                        {"database_bytes", s->database_bytes}, {"index_bytes", s->index_bytes},
                        {"spaces", s->spaces},         {"hnsw_spaces", s->hnsw_spaces},
                        {"index_rebuilds", s->index_rebuilds}, {"index_repairs", s->index_repairs}};
    auto problems = store.check_consistency();
    if (problems) j["consistency_problems"] = *problems;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cerr << "nadine-memory: unknown command '" << cmd << "'\n" << kUsage;
  return 2;
}

// ---- server mode ----

int rpc_failed(const grpc::Status& st) {
  std::cerr << "nadine-memory: " << st.error_code() << " " << st.error_message() << "\n";
  return 1;
}

void deadline(grpc::ClientContext& ctx, int seconds = 30) {
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(seconds));
}

int run_server(const Options& o) {
  auto stub = v1::Memory::NewStub(nadine::rpc::make_channel(o.server));  // TLS with a keystore
  const std::string& cmd = o.positional[0];
  if (cmd == "ingest") {
    if (o.positional.size() < 2) return std::cerr << kUsage, 2;
    const auto files = collect_documents(o.positional[1]);
    if (files.empty()) return std::cerr << "nadine-memory: no documents at " << o.positional[1] << "\n", 1;
    grpc::ClientContext ctx;
    deadline(ctx, 600);
    v1::IngestResponse response;
    auto writer = stub->IngestKnowledge(&ctx, &response);
    for (std::size_t i = 0; i < files.size(); ++i) {
      progress(i, files.size(), files[i].filename().string());
      v1::Document doc;
      doc.set_name(files[i].filename().string());
      doc.set_text(document_to_text(files[i].string(), read_file(files[i])));
      doc.set_mime_type(mime_type_for(files[i].string()));
      if (!writer->Write(doc)) break;
    }
    writer->WritesDone();
    auto st = writer->Finish();
    if (!st.ok()) return rpc_failed(st);
    progress(files.size(), files.size(), "done");
    std::cout << response.documents() << " documents, " << response.chunks() << " chunks\n";
    return 0;
  }
  if (cmd == "search") {
    if (o.positional.size() < 2) return std::cerr << kUsage, 2;
    v1::RetrieveRequest req;
    req.set_query(o.positional[1]);
    req.set_user_id(o.user);
    req.set_k(o.k);
    v1::RetrieveResponse r;
    grpc::ClientContext ctx;
    deadline(ctx);
    auto st = stub->Retrieve(&ctx, req, &r);
    if (!st.ok()) return rpc_failed(st);
    nlohmann::json j = {{"knowledge", nlohmann::json::array()}, {"episodic", nlohmann::json::array()}, {"elapsed_ms", r.elapsed_ms()}};
    for (const auto* list : {&r.knowledge(), &r.episodic()}) {
      for (const auto& p : *list) {
        nlohmann::json pj = {{"id", p.id()}, {"score", p.score()}, {"source", p.source()}, {"user_id", p.user_id()},
                             {"start_ns", p.start_time_ns()}, {"end_ns", p.end_time_ns()}, {"text", p.text()}};
        j[list == &r.knowledge() ? "knowledge" : "episodic"].push_back(pj);
      }
    }
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  if (cmd == "list" || cmd == "export") {
    if (o.positional.size() < 2) return std::cerr << kUsage, 2;
    v1::ListMemoriesRequest req;
    req.set_user_id(o.positional[1]);
    req.set_limit(cmd == "export" ? 100000 : o.limit);
    v1::ListMemoriesResponse r;
    grpc::ClientContext ctx;
    deadline(ctx);
    auto st = stub->ListMemories(&ctx, req, &r);
    if (!st.ok()) return rpc_failed(st);
    nlohmann::json j = {{"user_id", o.positional[1]}, {"total", r.total()}, {"segments", nlohmann::json::array()}};
    if (cmd == "export") j["partial"] = "segments only: the Memory gRPC API has no export call; run without --server for turns and vectors";
    for (const auto& s : r.segments()) {
      nlohmann::json ids = nlohmann::json::array();
      for (const auto& id : s.turn_ids()) ids.push_back(id);
      j["segments"].push_back({{"id", s.id()}, {"session_id", s.session_id()}, {"start_ns", s.start_time_ns()},
                               {"end_ns", s.end_time_ns()}, {"turn_ids", ids}, {"text", s.text()}});
    }
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  if (cmd == "forget") {
    if (o.positional.size() < 2) return std::cerr << kUsage, 2;
    v1::ForgetUserRequest req;
    req.set_user_id(o.positional[1]);
    v1::ForgetUserResponse r;
    grpc::ClientContext ctx;
    deadline(ctx);
    auto st = stub->ForgetUser(&ctx, req, &r);
    if (!st.ok()) return rpc_failed(st);
    std::cout << "forgot " << o.positional[1] << ": " << r.turns_deleted() << " turns, " << r.segments_deleted() << " memories\n";
    return 0;
  }
  if (cmd == "stats") {
    v1::StatsResponse r;
    grpc::ClientContext ctx;
    deadline(ctx);
    auto st = stub->Stats(&ctx, v1::StatsRequest(), &r);
    if (!st.ok()) return rpc_failed(st);
    std::cout << nlohmann::json{{"users", r.users()}, {"sessions", r.sessions()}, {"turns", r.turns()},
                                {"segments", r.segments()}, {"knowledge_chunks", r.knowledge_chunks()},
                                {"documents", r.documents()}, {"embedder", r.embedder()},
                                {"dimension", r.dimension()}, {"database_bytes", r.database_bytes()}}
                     .dump(2)
              << "\n";
    return 0;
  }
  std::cerr << "nadine-memory: unknown command '" << cmd << "'\n" << kUsage;
  return 2;
}

}  // namespace

// The store the live robot uses: memory.listen answering a health check within a second.
bool store_answers(const std::string& address) {
  auto channel = nadine::rpc::make_channel(address);
  return channel->WaitForConnected(std::chrono::system_clock::now() + std::chrono::seconds(1));
}

int main(int argc, char** argv) {
  nadine::log::init("nadine-memory", "warn");
  Options o;
  CLI::App app("nadine memory: the robot's memory (knowledge and what people told it)", "nadine memory");
  app.footer(kUsage);
  app.add_option("--config", o.config_file, "the robot config")->type_name("FILE");
  auto* data_dir = app.add_option("--data-dir", o.data_dir, "open this memory folder directly")->type_name("DIR");
  app.add_option("--server", o.server, "a running memory-store, e.g. 127.0.0.1:50053")
      ->type_name("ADDR")
      ->excludes(data_dir);
  app.add_option("--user", o.user, "search: one person's memories only")->type_name("U");
  app.add_option("--k", o.k, "search: how many passages (0: memory.k)")->check(CLI::Range(0, 100));
  app.add_option("--limit", o.limit, "list: at most this many segments")->check(CLI::Range(1, 1000000));
  app.add_flag("--json", o.json, "search: JSON output");
  app.add_option("COMMAND", o.positional, "ingest PATH | search QUERY | list USER | export USER | forget USER | stats")
      ->required();
  app.positionals_at_end(false);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  static const std::set<std::string> kCommands = {"ingest", "search", "list", "export", "forget", "stats"};
  if (!kCommands.count(o.positional[0])) {
    std::cerr << "nadine-memory: unknown command '" << o.positional[0] << "'\n" << kUsage;
    return 2;
  }
  if (!o.server.empty()) return run_server(o);
  MemoryConfig config;
  std::string data_base;
  try {
    const std::string path = nadine::resolve_config_path(o.config_file);
    auto root = nadine::load_robot_config(path);
    const nadine::RobotConfig robot = nadine::read_robot_config(root.child("robot"));
    nadine::ConfigNode memory_section = root.child("memory");
    config = read_memory_config(memory_section);
    // The same place the memory-store uses (services/memory-store/main.cpp): relative to the
    // robot's data directory, which is relative to the config's repository.
    if (o.data_dir.empty() && fs::path(config.data_dir).is_relative())
      config.data_dir = (fs::path(nadine::resolve_data_dir(robot, path)) / config.data_dir).string();
  } catch (const nadine::ConfigError& e) {
    std::cerr << "nadine-memory: config error: " << e.what() << "\n";
    return 2;
  }
  if (o.data_dir.empty() && o.positional[0] != "export" && store_answers(config.listen)) {
    std::cerr << "(the running memory-store at " << config.listen << ")\n";
    o.server = config.listen;
    return run_server(o);
  }
  return run_direct(o, config);
}
