// memory-store over DDS, end to end and in-process: dialogue/turn samples published on one
// participant reach the store through MemoryDdsAdapter on another, and Memory.Retrieve over a real
// gRPC server (127.0.0.1, OS-chosen port) finds them. A store that was down while turns were
// published catches up from the transient-local history, adding nothing twice.
#include <grpcpp/grpcpp.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "memory_dds_adapter.h"
#include "nadine/dds/endpoint.h"
#include "nadine/dds/test_participants.h"
#include "nadine/dds/topics.h"
#include "nadine/memory/memory_grpc_service.h"
#include "nadine/rpc/grpc_server.h"

using namespace std::chrono_literals;
using namespace nadine::memory;
namespace ndds = nadine::dds;
namespace v1 = nadine::memory::v1;
namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kStart = 1'700'000'000'000'000'000LL;

fs::path fresh_dir(const std::string& name) {
  auto dir = fs::path(NADINE_BINARY_DIR) / "test-tmp" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

MemoryConfig config_for(const fs::path& dir) {
  MemoryConfig c;
  c.data_dir = dir.string();
  return c;
}

nadine::DialogueTurn dds_turn(const std::string& user, const std::string& session, int n, const std::string& text) {
  nadine::DialogueTurn t;
  t.turn_id(user + "/" + session + "/" + std::to_string(n));
  t.user_id(user);
  t.session_id(session);
  t.role(n % 2 == 0 ? "user" : "assistant");
  t.text(text);
  t.stamp_unix_ns(kStart + static_cast<std::int64_t>(n) * 1'000'000'000LL);
  t.session_end(false);
  return t;
}

// What the agent publishes when a session ends: an "event" turn with no text to remember.
nadine::DialogueTurn end_of_session(const std::string& user, const std::string& session, int n) {
  nadine::DialogueTurn t = dds_turn(user, session, n, "session ended");
  t.turn_id(user + "/" + session + "/end");
  t.role("event");
  t.session_end(true);
  return t;
}

// The store, its DDS adapter on participant "a" and its gRPC service, as memory-store's main wires them.
struct StoreNode {
  std::unique_ptr<MemoryStore> store;
  std::unique_ptr<MemoryGrpcService> service;
  std::unique_ptr<nadine::rpc::GrpcServer> server;
  std::unique_ptr<MemoryDdsAdapter> adapter;
  std::unique_ptr<v1::Memory::Stub> stub;

  explicit StoreNode(const fs::path& dir) {
    auto opened = MemoryStore::open(config_for(dir));
    REQUIRE(opened.ok());
    store = std::move(*opened);
    service = std::make_unique<MemoryGrpcService>(*store);
    auto started = nadine::rpc::GrpcServer::start({}, {service.get()});
    REQUIRE(started.ok());
    server = std::move(*started);
    stub = v1::Memory::NewStub(
        grpc::CreateChannel("127.0.0.1:" + std::to_string(server->port()), grpc::InsecureChannelCredentials()));
    auto made = MemoryDdsAdapter::create(ndds::testing::participant("a"), *store);
    REQUIRE(made.ok());
    adapter = std::move(*made);
  }
  // The order of memory-store's shutdown: RPCs, then DDS, then the store.
  ~StoreNode() {
    server->shutdown();
    adapter.reset();
    (void)store->close();
  }

  v1::RetrieveResponse retrieve(const std::string& user, const std::string& query) {
    v1::RetrieveRequest request;
    request.set_user_id(user);
    request.set_query(query);
    v1::RetrieveResponse response;
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + 10s);
    const auto status = stub->Retrieve(&ctx, request, &response);
    REQUIRE(status.ok());
    return response;
  }

  v1::StatsResponse stats() {
    v1::StatsResponse response;
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + 10s);
    REQUIRE(stub->Stats(&ctx, v1::StatsRequest{}, &response).ok());
    return response;
  }
};

std::set<std::string> turn_ids_of(const v1::RetrieveResponse& r) {
  std::set<std::string> ids;
  for (const auto& p : r.episodic())
    for (const auto& id : p.turn_ids()) ids.insert(id);
  return ids;
}

}  // namespace

TEST_CASE("dialogue/turn over DDS reaches the store and Memory.Retrieve over gRPC finds it", "[dds]") {
  StoreNode node(fresh_dir("dds_retrieve"));
  auto turns = ndds::Publisher<nadine::DialogueTurn>::create(ndds::testing::participant("b"), ndds::topics::kDialogueTurn);
  REQUIRE(turns.ok());
  REQUIRE((*turns)->wait_for_matched(1, 10s));

  const std::vector<std::string> texts = {
      "My granddaughter plays the cello in the youth orchestra.", "How lovely, how old is she?",
      "She is twelve and practises every evening.",               "That takes discipline.",
      "Her teacher comes from Vienna.",                            "Vienna has a great musical tradition.",
      "We went to her concert last Sunday.",                       "How was the concert?",
      "She played a solo by Saint-Saens.",                         "The Swan is a beautiful piece.",
      "I cried a little, I admit.",                                "That is a proud grandmother's right."};
  for (int n = 0; n < static_cast<int>(texts.size()); ++n) REQUIRE((*turns)->write(dds_turn("mei", "v1", n, texts[n])));
  REQUIRE((*turns)->write(end_of_session("mei", "v1", static_cast<int>(texts.size()))));
  REQUIRE(node.adapter->wait_for_processed(static_cast<std::int64_t>(texts.size()) + 1, 20s));

  const auto found = node.retrieve("mei", "Which instrument does the granddaughter play?");
  REQUIRE(found.episodic_size() >= 1);
  CHECK(found.episodic(0).text().find("cello") != std::string::npos);
  CHECK(found.episodic(0).user_id() == "mei");
  CHECK(found.episodic(0).source() == "v1");
  // Window [0,10) and, closed by the event turn, the tail [8,12): every turn is in memory.
  const auto tail = node.retrieve("mei", "proud grandmother cried");
  REQUIRE(tail.episodic_size() >= 1);
  CHECK(tail.episodic(0).text().find("proud grandmother") != std::string::npos);
  const auto stats = node.stats();
  CHECK(stats.turns() == static_cast<int>(texts.size()));  // the event turn is not stored as dialogue
  CHECK(stats.segments() == 2);
  // Another user sees nothing of it.
  CHECK(node.retrieve("bob", "cello granddaughter").episodic_size() == 0);
  REQUIRE((*turns)->wait_for_acknowledgments(10s));
}

TEST_CASE("a dialogue/turn with invalid UTF-8 is remembered with U+FFFD, not refused", "[dds]") {
  // Issue #19: the store refuses invalid UTF-8, so a turn with one bad byte from any publisher was
  // lost; the adapter repairs it at the boundary.
  StoreNode node(fresh_dir("dds_bad_utf8"));
  auto turns = ndds::Publisher<nadine::DialogueTurn>::create(ndds::testing::participant("b"), ndds::topics::kDialogueTurn);
  REQUIRE(turns.ok());
  REQUIRE((*turns)->wait_for_matched(1, 10s));
  REQUIRE((*turns)->write(dds_turn("zoe", "v1", 0, "My name is Zo\xe9 and I keep bees \xff on my roof.")));
  REQUIRE((*turns)->write(dds_turn("zoe", "v1", 1, "Bees on a roof, how lovely!")));
  REQUIRE((*turns)->write(end_of_session("zoe", "v1", 2)));
  REQUIRE(node.adapter->wait_for_processed(3, 20s));
  CHECK(node.stats().turns() == 2);
  const auto found = node.retrieve("zoe", "bees roof");
  REQUIRE(found.episodic_size() >= 1);
  CHECK(found.episodic(0).text().find("Zo\xEF\xBF\xBD and I keep bees \xEF\xBF\xBD on my roof") != std::string::npos);
  REQUIRE((*turns)->wait_for_acknowledgments(10s));
}

TEST_CASE("a restarted store catches up on the transient-local dialogue/turn history", "[dds]") {
  const auto dir = fresh_dir("dds_catch_up");
  auto turns = ndds::Publisher<nadine::DialogueTurn>::create(ndds::testing::participant("b"), ndds::topics::kDialogueTurn);
  REQUIRE(turns.ok());
  auto text_of = [](int n) {
    return n < 6 ? "message " + std::to_string(n) + " about the lighthouse keeper"
                 : "message " + std::to_string(n) + " about the submarine voyage";
  };
  {
    StoreNode first(dir);
    REQUIRE((*turns)->wait_for_matched(1, 10s));
    for (int n = 0; n < 6; ++n) REQUIRE((*turns)->write(dds_turn("ana", "s1", n, text_of(n))));
    REQUIRE(first.adapter->wait_for_processed(6, 20s));
    CHECK(first.stats().turns() == 6);
    REQUIRE((*turns)->wait_for_acknowledgments(10s));
  }  // the store stops: its reader is gone

  // Published while no store is running: kept by the writer's transient-local history.
  for (int n = 6; n < 12; ++n) REQUIRE((*turns)->write(dds_turn("ana", "s1", n, text_of(n))));
  REQUIRE((*turns)->write(end_of_session("ana", "s1", 12)));

  StoreNode second(dir);
  // The new reader receives the whole history: the 6 turns it already has, 6 new ones, the event.
  REQUIRE(second.adapter->wait_for_processed(13, 20s));
  CHECK(second.adapter->turns_received() == 13);
  const auto stats = second.stats();
  CHECK(stats.turns() == 12);  // nothing stored twice
  const auto found = second.retrieve("ana", "submarine voyage");
  REQUIRE(found.episodic_size() >= 1);
  CHECK(found.episodic(0).text().find("submarine") != std::string::npos);
  // Every turn published while the store was down is in some segment.
  std::set<std::string> covered;
  for (const auto& query : {"submarine voyage", "lighthouse keeper"})
    for (const auto& id : turn_ids_of(second.retrieve("ana", query))) covered.insert(id);
  for (int n = 6; n < 12; ++n) CHECK(covered.count("ana/s1/" + std::to_string(n)) == 1);
  CHECK(second.store->check_consistency()->empty());
}
