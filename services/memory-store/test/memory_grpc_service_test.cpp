// The Memory service over a real gRPC server on 127.0.0.1 with an OS-chosen port, in-process.
#include <grpcpp/grpcpp.h>

#include <catch2/catch.hpp>
#include <filesystem>

#include "nadine/memory/memory_grpc_service.h"

using namespace nadine::memory;
namespace v1 = nadine::memory::v1;
namespace fs = std::filesystem;

namespace {
struct Fixture {
  std::unique_ptr<MemoryStore> store;
  std::unique_ptr<MemoryGrpcService> service;
  std::unique_ptr<grpc::Server> server;
  std::unique_ptr<v1::Memory::Stub> stub;

  explicit Fixture(const std::string& name) {
    const auto dir = fs::path(NADINE_BINARY_DIR) / "test-tmp" / name;
    fs::remove_all(dir);
    MemoryConfig config;
    config.data_dir = dir.string();
    auto opened = MemoryStore::open(config);
    REQUIRE(opened.ok());
    store = std::move(*opened);
    service = std::make_unique<MemoryGrpcService>(*store);
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(service.get());
    server = builder.BuildAndStart();
    REQUIRE(server);
    REQUIRE(port > 0);
    stub = v1::Memory::NewStub(grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
  }
  ~Fixture() { server->Shutdown(); }

  static void deadline(grpc::ClientContext& ctx) {
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  }
};

v1::Turn make_turn(const std::string& user, int n, const std::string& text, bool end = false) {
  v1::Turn t;
  t.set_turn_id(user + "-" + std::to_string(n));
  t.set_user_id(user);
  t.set_session_id("visit1");
  t.set_role(n % 2 ? "assistant" : "user");
  t.set_text(text);
  t.set_stamp_ns(1'700'000'000'000'000'000LL + n);
  t.set_session_end(end);
  return t;
}
}  // namespace

TEST_CASE("grpc: AppendTurns, Retrieve, ListMemories, Stats and ForgetUser round trip", "[grpc]") {
  Fixture f("grpc_roundtrip");
  v1::AppendTurnsRequest append;
  *append.add_turns() = make_turn("mei", 0, "My granddaughter plays the cello in an orchestra.");
  *append.add_turns() = make_turn("mei", 1, "Wonderful, which orchestra?");
  *append.add_turns() = make_turn("mei", 2, "The youth orchestra of Geneva.", true);
  v1::AppendTurnsResponse appended;
  {
    grpc::ClientContext ctx;
    Fixture::deadline(ctx);
    REQUIRE(f.stub->AppendTurns(&ctx, append, &appended).ok());
  }
  CHECK(appended.accepted() == 3);
  CHECK(appended.segments_created() == 1);
  {
    grpc::ClientContext ctx;
    Fixture::deadline(ctx);
    v1::AppendTurnsResponse again;
    REQUIRE(f.stub->AppendTurns(&ctx, append, &again).ok());
    CHECK(again.duplicates() == 3);
    CHECK(again.accepted() == 0);
  }
  {
    grpc::ClientContext ctx;
    Fixture::deadline(ctx);
    auto writer_ctx = std::make_unique<grpc::ClientContext>();
    Fixture::deadline(*writer_ctx);
    v1::IngestResponse ingested;
    auto writer = f.stub->IngestKnowledge(writer_ctx.get(), &ingested);
    v1::Document doc;
    doc.set_name("robot.md");
    doc.set_text("Nadine is a humanoid social robot. She remembers the people she meets.");
    REQUIRE(writer->Write(doc));
    writer->WritesDone();
    REQUIRE(writer->Finish().ok());
    CHECK(ingested.documents() == 1);
    CHECK(ingested.chunks() == 1);
  }
  v1::RetrieveRequest query;
  query.set_user_id("mei");
  query.set_query("Which instrument does the granddaughter play?");
  v1::RetrieveResponse found;
  {
    grpc::ClientContext ctx;
    Fixture::deadline(ctx);
    REQUIRE(f.stub->Retrieve(&ctx, query, &found).ok());
  }
  REQUIRE(found.episodic_size() == 1);
  CHECK(found.episodic(0).text().find("cello") != std::string::npos);
  CHECK(found.episodic(0).kind() == v1::EPISODIC);
  CHECK(found.episodic(0).turn_ids_size() == 3);
  CHECK(found.episodic(0).source() == "visit1");
  CHECK(found.knowledge_size() == 1);
  {
    v1::RetrieveRequest only_knowledge = query;
    only_knowledge.add_kinds(v1::KNOWLEDGE);
    grpc::ClientContext ctx;
    Fixture::deadline(ctx);
    v1::RetrieveResponse r;
    REQUIRE(f.stub->Retrieve(&ctx, only_knowledge, &r).ok());
    CHECK(r.episodic_size() == 0);
    CHECK(r.knowledge_size() == 1);
  }
  {
    grpc::ClientContext ctx;
    Fixture::deadline(ctx);
    v1::ListMemoriesRequest list;
    list.set_user_id("mei");
    v1::ListMemoriesResponse listed;
    REQUIRE(f.stub->ListMemories(&ctx, list, &listed).ok());
    CHECK(listed.total() == 1);
    CHECK(listed.segments(0).turn_ids(0) == "mei-0");
  }
  {
    grpc::ClientContext ctx;
    Fixture::deadline(ctx);
    v1::StatsResponse stats;
    REQUIRE(f.stub->Stats(&ctx, v1::StatsRequest(), &stats).ok());
    CHECK(stats.users() == 1);
    CHECK(stats.turns() == 3);
    CHECK(stats.documents() == 1);
    CHECK(stats.dimension() == f.store->embedder().dim());
    CHECK(stats.embedder().rfind("hash-tfidf-v1", 0) == 0);
  }
  {
    grpc::ClientContext ctx;
    Fixture::deadline(ctx);
    v1::ForgetUserRequest forget;
    forget.set_user_id("mei");
    v1::ForgetUserResponse forgot;
    REQUIRE(f.stub->ForgetUser(&ctx, forget, &forgot).ok());
    CHECK(forgot.turns_deleted() == 3);
    CHECK(forgot.segments_deleted() == 1);
  }
  {
    grpc::ClientContext ctx;
    Fixture::deadline(ctx);
    v1::RetrieveResponse r;
    REQUIRE(f.stub->Retrieve(&ctx, query, &r).ok());
    CHECK(r.episodic_size() == 0);
  }
}

TEST_CASE("grpc: bad requests get INVALID_ARGUMENT, not a crash", "[grpc]") {
  Fixture f("grpc_errors");
  {
    grpc::ClientContext ctx;
    Fixture::deadline(ctx);
    v1::AppendTurnsRequest append;
    auto t = make_turn("x", 0, "hi");
    t.set_role("narrator");
    *append.add_turns() = t;
    v1::AppendTurnsResponse r;
    auto status = f.stub->AppendTurns(&ctx, append, &r);
    CHECK(status.error_code() == grpc::StatusCode::INVALID_ARGUMENT);
  }
  {
    grpc::ClientContext ctx;
    Fixture::deadline(ctx);
    v1::RetrieveRequest q;
    q.set_query("hello");
    q.add_kinds(v1::EPISODIC);
    v1::RetrieveResponse r;
    CHECK(f.stub->Retrieve(&ctx, q, &r).error_code() == grpc::StatusCode::INVALID_ARGUMENT);
  }
  {
    grpc::ClientContext ctx;
    Fixture::deadline(ctx);
    v1::ForgetUserRequest forget;
    v1::ForgetUserResponse r;
    CHECK(f.stub->ForgetUser(&ctx, forget, &r).error_code() == grpc::StatusCode::INVALID_ARGUMENT);
  }
  {
    grpc::ClientContext ctx;
    Fixture::deadline(ctx);
    v1::RetrieveRequest q;
    q.set_user_id("nobody");
    q.set_query("anything at all");
    v1::RetrieveResponse r;
    REQUIRE(f.stub->Retrieve(&ctx, q, &r).ok());  // empty spaces: empty lists, never an error
    CHECK(r.episodic_size() == 0);
    CHECK(r.knowledge_size() == 0);
  }
}
