// gRPC with a keystore: the real memory-store executable, secured by NADINE_KEYSTORE, answers only
// clients that present a certificate of the keystore's identity CA that has not expired. A client
// without a certificate, with one from another CA, or with an expired one gets no Retrieve and no
// ForgetUser; the memories it tried to erase are still there afterwards.
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>

#include "memory.grpc.pb.h"
#include "nadine/dds/test_participants.h"
#include "nadine/rpc/grpc_server.h"
#include "nadine/security/keystore.h"
#include "nadine/security_tool/keystore_builder.h"
#include "nadine_child.h"

namespace fs = std::filesystem;
namespace v1 = nadine::memory::v1;
namespace st = nadine::security_tool;
using namespace std::chrono_literals;
using nadine::system_test::Child;

namespace {

std::string read(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// One keystore (and a foreign one) for the binary, with an expired identity for the refusal case.
struct Keystores {
  fs::path root = fs::temp_directory_path() / ("nadine_security_grpc_" + std::to_string(::getpid()));
  fs::path robot = root / "robot";
  fs::path foreign = root / "foreign";
  Keystores() {
    fs::remove_all(root);
    st::IssueOptions options;
    options.days = 2;
    REQUIRE(st::init_keystore(robot, options));
    REQUIRE(st::init_keystore(foreign, options));
    st::IssueOptions expired;
    expired.days = 1;
    expired.not_before = std::chrono::system_clock::now() - std::chrono::hours(24 * 30);
    REQUIRE(st::add_identity(robot, "stale-client", std::nullopt, expired));
  }
  ~Keystores() { fs::remove_all(root); }
};

Keystores& keystores() {
  static Keystores k;
  return k;
}

nadine::security::IdentityFiles identity(const fs::path& keystore, const std::string& name) {
  return nadine::security::identity_files(keystore, name, false, "test");
}

// The real memory-store, secured, on a port the OS chose (read back from its log).
struct SecuredMemoryStore {
  fs::path dir = keystores().root / "memory";
  std::unique_ptr<Child> child;
  std::string address;

  SecuredMemoryStore() {
    fs::create_directories(dir);
    const fs::path config = dir / "robot.yaml";
    std::ofstream(config) << "robot:\n  data_dir: " << dir.string() << "\n"
                          << "memory:\n  listen: 127.0.0.1:0\n  data_dir: memory\n";
    setenv("NADINE_KEYSTORE", keystores().robot.c_str(), 1);
    child =
        std::make_unique<Child>(std::vector<std::string>{nadine::system_test::bin_dir() + "/memory-store",
                                                         "--config", config.string(), "--domain",
                                                         std::to_string(nadine::dds::testing::test_domain())},
                                dir / "memory-store.log");
    unsetenv("NADINE_KEYSTORE");
    const std::regex serving(R"(Memory gRPC service on (127\.0\.0\.1:[0-9]+))");
    for (int i = 0; i < 3000 && address.empty(); ++i) {
      std::smatch m;
      const std::string log = read(dir / "memory-store.log");
      if (std::regex_search(log, m, serving)) address = m[1];
      if (log.find("config error") != std::string::npos || log.find("stopped (exit") != std::string::npos)
        break;
      if (address.empty()) std::this_thread::sleep_for(10ms);
    }
    INFO(read(dir / "memory-store.log"));
    REQUIRE(!address.empty());
    REQUIRE(
        read(dir / "memory-store.log").find("requires TLS client certificates (identity 'memory-store')") !=
        std::string::npos);
  }
};

SecuredMemoryStore& memory_store() {
  static SecuredMemoryStore m;
  return m;
}

std::unique_ptr<v1::Memory::Stub> stub(const std::shared_ptr<grpc::Channel>& channel) {
  return v1::Memory::NewStub(channel);
}

grpc::Status retrieve(v1::Memory::Stub& s, const std::string& user) {
  grpc::ClientContext context;
  nadine::rpc::set_deadline(context, 5s);
  v1::RetrieveRequest request;
  request.set_user_id(user);
  request.set_query("what do you know about me");
  v1::RetrieveResponse response;
  return s.Retrieve(&context, request, &response);
}

grpc::Status forget(v1::Memory::Stub& s, const std::string& user, v1::ForgetUserResponse* out = nullptr) {
  grpc::ClientContext context;
  nadine::rpc::set_deadline(context, 5s);
  v1::ForgetUserRequest request;
  request.set_user_id(user);
  v1::ForgetUserResponse response;
  const auto status = s.ForgetUser(&context, request, &response);
  if (out) *out = response;
  return status;
}

int turns_stored(v1::Memory::Stub& s) {
  grpc::ClientContext context;
  nadine::rpc::set_deadline(context, 5s);
  v1::StatsResponse stats;
  REQUIRE(s.Stats(&context, v1::StatsRequest{}, &stats).ok());
  return stats.turns();
}

// A client of the robot's CA (the agent's identity) that stores two turns of u-7.
std::unique_ptr<v1::Memory::Stub> agent_with_memories() {
  auto agent = stub(nadine::rpc::make_channel(memory_store().address, identity(keystores().robot, "agent")));
  grpc::ClientContext context;
  nadine::rpc::set_deadline(context, 5s);
  v1::AppendTurnsRequest request;
  for (int i = 0; i < 2; ++i) {
    v1::Turn* t = request.add_turns();
    t->set_turn_id("t-security-" + std::to_string(i));
    t->set_user_id("u-7");
    t->set_session_id("s-1");
    t->set_role(i == 0 ? "user" : "assistant");
    t->set_text(i == 0 ? "My daughter is called Ada." : "What a lovely name.");
    t->set_stamp_ns(1'700'000'000'000'000'000LL + i);
  }
  v1::AppendTurnsResponse response;
  const auto status = agent->AppendTurns(&context, request, &response);
  INFO(nadine::rpc::describe(status));
  REQUIRE(status.ok());
  return agent;
}

void refused(v1::Memory::Stub& intruder, v1::Memory::Stub& agent) {
  const int before = turns_stored(agent);
  REQUIRE(before >= 2);
  const auto r = retrieve(intruder, "u-7");
  INFO("Retrieve: " << nadine::rpc::describe(r));
  CHECK(r.error_code() == grpc::StatusCode::UNAVAILABLE);  // the TLS handshake failed: no call was made
  const auto f = forget(intruder, "u-7");
  INFO("ForgetUser: " << nadine::rpc::describe(f));
  CHECK(f.error_code() == grpc::StatusCode::UNAVAILABLE);
  CHECK(turns_stored(agent) == before);  // nothing was forgotten
}

}  // namespace

TEST_CASE("memory-store with a keystore serves a client of the robot's CA") {
  auto agent = agent_with_memories();
  CHECK(retrieve(*agent, "u-7").ok());
  CHECK(turns_stored(*agent) >= 2);
}

TEST_CASE("a plaintext client is refused: no Retrieve, no ForgetUser") {
  auto agent = agent_with_memories();
  auto intruder = stub(grpc::CreateChannel(memory_store().address, grpc::InsecureChannelCredentials()));
  refused(*intruder, *agent);
}

TEST_CASE("a TLS client without a client certificate is refused") {
  auto agent = agent_with_memories();
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs =
      read(nadine::security::layout::identity_ca_cert(keystores().robot));  // trusts the server
  auto intruder = stub(grpc::CreateChannel(memory_store().address, grpc::SslCredentials(ssl)));
  refused(*intruder, *agent);
}

TEST_CASE("a client certificate from another CA is refused") {
  auto agent = agent_with_memories();
  // Its own CA signed it; it even trusts the robot's CA for the server's side.
  auto foreign = identity(keystores().foreign, "agent");
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = read(nadine::security::layout::identity_ca_cert(keystores().robot));
  ssl.pem_private_key = read(foreign.private_key);
  ssl.pem_cert_chain = read(foreign.certificate);
  auto intruder = stub(grpc::CreateChannel(memory_store().address, grpc::SslCredentials(ssl)));
  refused(*intruder, *agent);
}

TEST_CASE("an expired client certificate of the robot's CA is refused") {
  auto agent = agent_with_memories();
  auto intruder =
      stub(nadine::rpc::make_channel(memory_store().address, identity(keystores().robot, "stale-client")));
  refused(*intruder, *agent);
}

TEST_CASE("a robot identity not granted a memory method is refused it: the agent may not forget, the dashboard not read") {
  auto agent = agent_with_memories();
  const int before = turns_stored(*agent);
  const auto forgot = forget(*agent, "u-7");
  INFO("agent ForgetUser: " << nadine::rpc::describe(forgot));
  CHECK(forgot.error_code() == grpc::StatusCode::PERMISSION_DENIED);
  CHECK(forgot.error_message().find("identity 'agent' may not call /nadine.memory.v1.Memory/ForgetUser") !=
        std::string::npos);
  auto dashboard = stub(nadine::rpc::make_channel(memory_store().address, identity(keystores().robot, "dashboard")));
  const auto read = retrieve(*dashboard, "u-7");
  INFO("dashboard Retrieve: " << nadine::rpc::describe(read));
  CHECK(read.error_code() == grpc::StatusCode::PERMISSION_DENIED);
  CHECK(turns_stored(*agent) == before);  // nothing was forgotten
}

TEST_CASE("ForgetUser works for the memory tool's identity (the refusals above were not a broken call)") {
  auto agent = agent_with_memories();
  auto tool = stub(nadine::rpc::make_channel(memory_store().address, identity(keystores().robot, "nadine-memory")));
  v1::ForgetUserResponse response;
  const auto status = forget(*tool, "u-7", &response);
  INFO(nadine::rpc::describe(status));
  REQUIRE(status.ok());
  CHECK(response.turns_deleted() >= 2);
}

TEST_CASE("memory-store refuses to listen beyond loopback without TLS, naming the key") {
  const fs::path dir = keystores().root / "open";
  fs::create_directories(dir);
  const fs::path config = dir / "robot.yaml";
  std::ofstream(config) << "robot:\n  data_dir: " << dir.string() << "\n"
                        << "memory:\n  listen: 0.0.0.0:0\n  data_dir: memory\n";
  Child open({nadine::system_test::bin_dir() + "/memory-store", "--config", config.string(), "--domain",
              std::to_string(nadine::dds::testing::test_domain())},
             dir / "log");
  CHECK(open.wait() == 2);
  INFO(open.output());
  CHECK(open.output().find("memory.listen: 0.0.0.0:0 is not a loopback address") != std::string::npos);
}
