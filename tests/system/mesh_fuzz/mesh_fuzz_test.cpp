// Issue #19, "a fuzz test across the mesh": the whole default launch list (as `nadine up` starts it,
// through the same supervisor) on this test's private domain, then seeded hostile values into every
// field of every topic a service subscribes to (mesh_fuzz_fill.h, generated from the IDL) and every
// field of every gRPC method's request (protobuf reflection). Then:
//   - no service restarted or exited (the supervisor's restart count stays 0 for each);
//   - every RPC answered or refused with a status code (never the deadline: a wedged handler);
//   - the robot still answers a normal utterance, from a user whose id is 64 bytes long, and the
//     turn reaches dialogue/turn with that id whole.
// The actuator simulator is left out: its pseudo-terminals live at fixed /tmp paths another test
// may hold (actuator-bridge runs without it, as in up_status_test).
#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <grpcpp/grpcpp.h>

#include <catch2/catch.hpp>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "health.grpc.pb.h"
#include "llm.grpc.pb.h"
#include "memory.grpc.pb.h"
#include "mesh_fuzz_fill.h"
#include "nadine/cli/supervisor.h"
#include "nadine/common/clock.h"
#include "nadine/common/lifecycle.h"
#include "nadine/common/user_id.h"
#include "nadine/dds/endpoint.h"
#include "nadine/dds/test_participants.h"
#include "nadine/dds/topics.h"
#include "nadine/text/utf8.h"
#include "nadine_child.h"
#include "tools.grpc.pb.h"

namespace fs = std::filesystem;
namespace ndds = nadine::dds;
namespace pb = google::protobuf;
using nadine::mesh_fuzz::fuzz_fill;
using nadine::mesh_fuzz::Hostile;
using nadine::system_test::bin_dir;
using namespace std::chrono_literals;

namespace {

const std::vector<std::string> kServices = {"llm-gateway",      "tool-hub",        "memory-store",   "affect-engine",
                                            "agent",            "animation-engine", "actuator-bridge", "sensor-gateway",
                                            "vision",           "asr-bridge",      "dashboard"};
constexpr std::uint64_t kSeed = 19;         // issue #19
constexpr int kSamplesPerTopic = 40;
constexpr int kCallsPerMethod = 25;

// --- DDS: every subscribed topic, hostile samples ------------------------------------------------

template <class T>
int publish_hostile(const std::shared_ptr<ndds::Participant>& participant, const ndds::TopicSpec& spec, Hostile& h,
                    std::vector<std::string>& notes) {
  auto publisher = ndds::Publisher<T>::create(participant, spec);
  REQUIRE(publisher.ok());
  auto& pub = **publisher;
  // Every subscriber of the table is running, so at least one must match.
  REQUIRE(pub.wait_for_matched(1, 30s));
  int refused = 0;
  for (int i = 0; i < kSamplesPerTopic; ++i) {
    T sample;
    fuzz_fill(sample, h);
    if (!pub.write(sample)) ++refused;  // e.g. a sample over the transport's limit: the writer's refusal
    if (i % 8 == 7) std::this_thread::sleep_for(20ms);  // let a reliable history drain
  }
  pub.wait_for_acknowledgments(10s);
  if (refused) notes.push_back(std::string(spec.name) + ": " + std::to_string(refused) + " samples refused by the writer");
  return kSamplesPerTopic - refused;
}

// --- gRPC: every method, requests filled by reflection -------------------------------------------

// `utf8_only`: strings repaired first, so the request gets past protobuf's own UTF-8 check and
// reaches the handler (the other half tests that check).
void fill_message(pb::Message& m, Hostile& h, int depth, bool utf8_only) {
  const pb::Descriptor* d = m.GetDescriptor();
  const pb::Reflection* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    const bool nested = f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE;
    if (nested && depth >= 3) continue;
    const int n = f->is_repeated() ? static_cast<int>(h.count(nested || f->cpp_type() == pb::FieldDescriptor::CPPTYPE_STRING ? 4 : 0)) : 1;
    for (int k = 0; k < n; ++k) {
      switch (f->cpp_type()) {
        case pb::FieldDescriptor::CPPTYPE_STRING: {
          // Strings up to 100 kB (gRPC's 4 MB message limit is the transport's business).
          const std::string s = utf8_only ? nadine::text::repair_utf8(h.text(100000)) : h.text(100000);
          f->is_repeated() ? r->AddString(&m, f, s) : r->SetString(&m, f, s);
          break;
        }
#define NADINE_FILL(CPP, TYPE, NAME)                                                               \
  case pb::FieldDescriptor::CPP: {                                                                 \
    const TYPE v = h.number<TYPE>();                                                               \
    f->is_repeated() ? r->Add##NAME(&m, f, v) : r->Set##NAME(&m, f, v);                            \
    break;                                                                                         \
  }
        NADINE_FILL(CPPTYPE_INT32, std::int32_t, Int32)
        NADINE_FILL(CPPTYPE_INT64, std::int64_t, Int64)
        NADINE_FILL(CPPTYPE_UINT32, std::uint32_t, UInt32)
        NADINE_FILL(CPPTYPE_UINT64, std::uint64_t, UInt64)
        NADINE_FILL(CPPTYPE_FLOAT, float, Float)
        NADINE_FILL(CPPTYPE_DOUBLE, double, Double)
#undef NADINE_FILL
        case pb::FieldDescriptor::CPPTYPE_BOOL:
          f->is_repeated() ? r->AddBool(&m, f, h.flag()) : r->SetBool(&m, f, h.flag());
          break;
        case pb::FieldDescriptor::CPPTYPE_ENUM: {
          // Open proto3 enums: any number, named or not.
          const int v = h.pick(3) == 0 ? h.number<std::int32_t>() : f->enum_type()->value(h.pick(f->enum_type()->value_count()))->number();
          f->is_repeated() ? r->AddEnumValue(&m, f, v) : r->SetEnumValue(&m, f, v);
          break;
        }
        case pb::FieldDescriptor::CPPTYPE_MESSAGE:
          fill_message(f->is_repeated() ? *r->AddMessage(&m, f) : *r->MutableMessage(&m, f), h, depth + 1, utf8_only);
          break;
      }
    }
  }
}

bool g_utf8_only = false;  // alternates per round in fuzz_grpc

template <class Request>
Request hostile(Hostile& h) {
  Request request;
  fill_message(request, h, 0, g_utf8_only);
  return request;
}

struct RpcOutcomes {
  std::map<std::string, std::map<grpc::StatusCode, int>> codes;  // "Service/Method" -> code -> count
  std::vector<std::string> unanswered;                           // deadline exceeded: no answer at all
  void add(const std::string& method, const grpc::Status& status) {
    codes[method][status.error_code()]++;
    if (status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) {
      unanswered.push_back(method + ": " + status.error_message());
    }
  }
};

std::unique_ptr<grpc::ClientContext> context_for(std::chrono::seconds deadline = 20s) {
  auto c = std::make_unique<grpc::ClientContext>();
  c->set_deadline(std::chrono::system_clock::now() + deadline);
  return c;
}

std::string service_methods(const std::string& name) {
  const pb::ServiceDescriptor* s = pb::DescriptorPool::generated_pool()->FindServiceByName(name);
  if (!s) return "(no service " + name + ")";
  std::string out;
  for (int i = 0; i < s->method_count(); ++i) out += (out.empty() ? "" : ",") + s->method(i)->name();
  return out;
}

void fuzz_grpc(Hostile& h, RpcOutcomes& out) {
  namespace llm = nadine::llm::v1;
  namespace mem = nadine::memory::v1;
  namespace tools = nadine::tools::v1;
  namespace health = grpc::health::v1;
  const auto llm_channel = grpc::CreateChannel("127.0.0.1:50051", grpc::InsecureChannelCredentials());
  const auto tools_channel = grpc::CreateChannel("127.0.0.1:50052", grpc::InsecureChannelCredentials());
  const auto memory_channel = grpc::CreateChannel("127.0.0.1:50053", grpc::InsecureChannelCredentials());
  auto llm_stub = llm::Llm::NewStub(llm_channel);
  auto tools_stub = tools::Tools::NewStub(tools_channel);
  auto memory_stub = mem::Memory::NewStub(memory_channel);

  // Every method of every service is called below: a method added to a .proto without a caller
  // here fails this check.
  CHECK(service_methods("nadine.llm.v1.Llm") == "Chat,Embed");
  CHECK(service_methods("nadine.memory.v1.Memory") == "Retrieve,IngestKnowledge,AppendTurns,ListMemories,ForgetUser,Stats");
  CHECK(service_methods("nadine.tools.v1.Tools") == "List,Invoke");
  CHECK(service_methods("grpc.health.v1.Health") == "Check,Watch");

  for (int i = 0; i < kCallsPerMethod; ++i) {
    g_utf8_only = i % 2 == 1;
    {
      auto c = context_for();
      const auto request = hostile<llm::ChatRequest>(h);
      auto reader = llm_stub->Chat(c.get(), request);
      llm::ChatChunk chunk;
      while (reader->Read(&chunk)) {
      }
      out.add("Llm/Chat", reader->Finish());
    }
    {
      auto c = context_for();
      llm::EmbedResponse response;
      out.add("Llm/Embed", llm_stub->Embed(c.get(), hostile<llm::EmbedRequest>(h), &response));
    }
    {
      auto c = context_for();
      mem::RetrieveResponse response;
      out.add("Memory/Retrieve", memory_stub->Retrieve(c.get(), hostile<mem::RetrieveRequest>(h), &response));
    }
    {
      auto c = context_for();
      mem::IngestResponse response;
      auto writer = memory_stub->IngestKnowledge(c.get(), &response);
      const int documents = h.pick(3) + 1;
      for (int d = 0; d < documents; ++d) {
        if (!writer->Write(hostile<mem::Document>(h))) break;
      }
      writer->WritesDone();
      out.add("Memory/IngestKnowledge", writer->Finish());
    }
    {
      auto c = context_for();
      mem::AppendTurnsResponse response;
      out.add("Memory/AppendTurns", memory_stub->AppendTurns(c.get(), hostile<mem::AppendTurnsRequest>(h), &response));
    }
    {
      auto c = context_for();
      mem::ListMemoriesResponse response;
      out.add("Memory/ListMemories", memory_stub->ListMemories(c.get(), hostile<mem::ListMemoriesRequest>(h), &response));
    }
    {
      auto c = context_for();
      mem::ForgetUserResponse response;
      out.add("Memory/ForgetUser", memory_stub->ForgetUser(c.get(), hostile<mem::ForgetUserRequest>(h), &response));
    }
    {
      auto c = context_for();
      mem::StatsResponse response;
      out.add("Memory/Stats", memory_stub->Stats(c.get(), hostile<mem::StatsRequest>(h), &response));
    }
    {
      auto c = context_for();
      tools::ListResponse response;
      out.add("Tools/List", tools_stub->List(c.get(), hostile<tools::ListRequest>(h), &response));
    }
    {
      auto c = context_for();
      tools::ToolResult response;
      auto call = hostile<tools::ToolCall>(h);
      // Half the calls name a real tool, so the arguments reach its parser.
      static const char* kTools[] = {"weather", "wikipedia", "web_search", "news"};
      if (h.flag()) call.set_name(kTools[h.pick(4)]);
      out.add("Tools/Invoke", tools_stub->Invoke(c.get(), call, &response));
    }
    for (const auto& channel : {llm_channel, tools_channel, memory_channel}) {
      auto stub = health::Health::NewStub(channel);
      {
        auto c = context_for();
        health::HealthCheckResponse response;
        out.add("Health/Check", stub->Check(c.get(), hostile<health::HealthCheckRequest>(h), &response));
      }
      {
        // Watch streams until the client goes: the first answer (or a refusal) is what counts.
        auto c = context_for();
        auto reader = stub->Watch(c.get(), hostile<health::HealthCheckRequest>(h));
        health::HealthCheckResponse response;
        if (reader->Read(&response)) {
          c->TryCancel();
          while (reader->Read(&response)) {
          }
          const grpc::Status s = reader->Finish();
          out.add("Health/Watch", s.error_code() == grpc::StatusCode::CANCELLED ? grpc::Status::OK : s);
        } else {
          out.add("Health/Watch", reader->Finish());
        }
      }
    }
  }
}

std::string describe(const RpcOutcomes& o) {
  std::ostringstream s;
  for (const auto& [method, codes] : o.codes) {
    s << method << ":";
    for (const auto& [code, n] : codes) s << " " << static_cast<int>(code) << "x" << n;
    s << "\n";
  }
  return s.str();
}

// The supervisor of `nadine up`, polled on its own thread; restarts and pids read under the lock.
class Mesh {
 public:
  Mesh(const fs::path& config, const std::string& domain, const fs::path& log) : out_(log) {
    std::vector<nadine::cli::ChildSpec> children;
    for (const auto& s : kServices) {
      children.push_back({s, {bin_dir() + "/" + s, "--config", config.string(), "--domain", domain}, true});
    }
    nadine::cli::SupervisorOptions options;
    options.color = false;
    options.initial_backoff = 200ms;
    supervisor_ = std::make_unique<nadine::cli::Supervisor>(std::move(children), options, out_);
    supervisor_->start_all();
    thread_ = std::thread([this] {
      while (!stop_) {
        {
          std::lock_guard lock(mutex_);
          supervisor_->poll(50ms);
        }
        std::this_thread::sleep_for(5ms);  // lets restarts() in
      }
    });
  }
  ~Mesh() {
    stop_ = true;
    thread_.join();
    supervisor_->stop_all();
  }
  std::map<std::string, int> restarts() {
    std::lock_guard lock(mutex_);
    std::map<std::string, int> r;
    for (const auto& s : kServices) r[s] = supervisor_->restarts_of(s);
    return r;
  }
  std::vector<std::string> not_running() {
    std::lock_guard lock(mutex_);
    std::vector<std::string> gone;
    for (const auto& s : kServices) {
      if (supervisor_->pid_of(s) == 0) gone.push_back(s);
    }
    return gone;
  }

 private:
  std::ofstream out_;
  std::unique_ptr<nadine::cli::Supervisor> supervisor_;
  std::mutex mutex_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

std::string tail_of(const fs::path& log, std::size_t bytes = 6000) {
  std::ifstream in(log);
  std::string all{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  return all.size() > bytes ? all.substr(all.size() - bytes) : all;
}

}  // namespace

TEST_CASE("hostile values on every topic and every RPC restart no service, and the robot still answers", "[system]") {
  const fs::path dir = fs::temp_directory_path() / ("nadine-mesh-fuzz-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "data");
  const fs::path config = dir / "robot.yaml";
  std::ofstream(config) << "robot:\n  name: Nadine\n  data_dir: " << (dir / "data").string() << "\n  log_level: info\n";
  const std::string domain = std::to_string(ndds::testing::test_domain());
  const fs::path log = dir / "mesh.log";

  std::mutex mutex;
  std::condition_variable changed;
  std::map<std::string, std::uint8_t> state;
  auto participant = ndds::testing::participant("a");
  auto beats = ndds::Subscriber<nadine::Heartbeat>::create(participant, ndds::topics::kHeartbeat,
                                                           [&](const nadine::Heartbeat& hb) {
                                                             std::lock_guard lock(mutex);
                                                             state[hb.service().to_string()] = hb.state();
                                                             changed.notify_all();
                                                           })
                   .value();
  Mesh mesh(config, domain, log);
  {
    std::unique_lock lock(mutex);
    const bool all_active = changed.wait_for(lock, 90s, [&] {
      for (const auto& s : kServices) {
        auto it = state.find(s);
        if (it == state.end() || it->second != static_cast<std::uint8_t>(nadine::LifecycleState::kActive)) return false;
      }
      return true;
    });
    INFO(tail_of(log));
    REQUIRE(all_active);
  }

  Hostile h(kSeed);
  std::vector<std::string> notes;
  int published = 0;
  {
    auto fuzzer = ndds::testing::participant("b");
    namespace t = ndds::topics;
    // Every topic some service subscribes to (common/dds topic_access), in the table's order.
    published += publish_hostile<nadine::VideoFrame>(fuzzer, t::kVideoFrame, h, notes);
    published += publish_hostile<nadine::AudioChunk>(fuzzer, t::kAudioChunk, h, notes);
    published += publish_hostile<nadine::FaceArray>(fuzzer, t::kFaces, h, notes);
    published += publish_hostile<nadine::UserState>(fuzzer, t::kUserState, h, notes);
    published += publish_hostile<nadine::VoiceActivity>(fuzzer, t::kVoiceActivity, h, notes);
    published += publish_hostile<nadine::Utterance>(fuzzer, t::kUtterance, h, notes);
    published += publish_hostile<nadine::RobotResponse>(fuzzer, t::kRobotResponse, h, notes);
    published += publish_hostile<nadine::DialogueTurn>(fuzzer, t::kDialogueTurn, h, notes);
    published += publish_hostile<nadine::AgentStatus>(fuzzer, t::kAgentStatus, h, notes);
    published += publish_hostile<nadine::MemoryEvent>(fuzzer, t::kMemoryEvent, h, notes);
    published += publish_hostile<nadine::AffectState>(fuzzer, t::kAffectState, h, notes);
    published += publish_hostile<nadine::RobotSpeech>(fuzzer, t::kRobotSpeech, h, notes);
    published += publish_hostile<nadine::AudioChunk>(fuzzer, t::kAudioOut, h, notes);
    published += publish_hostile<nadine::AnimationFrame>(fuzzer, t::kAnimationFrame, h, notes);
    published += publish_hostile<nadine::ActuatorState>(fuzzer, t::kActuatorState, h, notes);
    published += publish_hostile<nadine::EmergencyStop>(fuzzer, t::kEmergencyStop, h, notes);
    published += publish_hostile<nadine::Heartbeat>(fuzzer, t::kHeartbeat, h, notes);
    // The last estop sample may have engaged the stop; release it so the robot is as it was.
    auto estop = ndds::Publisher<nadine::EmergencyStop>::create(fuzzer, t::kEmergencyStop).value();
    estop->wait_for_matched(1, 10s);
    nadine::EmergencyStop released;
    released.engaged(false);
    released.reason("mesh fuzz test done");
    estop->write(released);
    estop->wait_for_acknowledgments(10s);
  }
  INFO("DDS notes:\n" << [&] {
    std::string s;
    for (const auto& n : notes) s += n + "\n";
    return s;
  }());
  CHECK(published > 0);

  RpcOutcomes rpcs;
  fuzz_grpc(h, rpcs);
  INFO("gRPC outcomes (code x count):\n" << describe(rpcs));
  for (const auto& u : rpcs.unanswered) FAIL_CHECK("no answer: " << u);

  // A normal visitor afterwards, with a 64-byte id (a URN around a UUID and a badge number).
  const std::string user = "urn:uuid:0f8fad5b-d9cb-469f-a165-70867728950e:badge-000012345678";
  REQUIRE(user.size() == nadine::kMaxUserIdBytes);
  {
    auto visitor = ndds::testing::participant("c");
    auto presence = ndds::Publisher<nadine::UserState>::create(visitor, ndds::topics::kUserState).value();
    auto utterances = ndds::Publisher<nadine::Utterance>::create(visitor, ndds::topics::kUtterance).value();
    auto responses = ndds::Subscriber<nadine::RobotResponse>::create(visitor, ndds::topics::kRobotResponse).value();
    auto turns = ndds::Subscriber<nadine::DialogueTurn>::create(visitor, ndds::topics::kDialogueTurn).value();
    REQUIRE(utterances->wait_for_matched(1, 30s));
    nadine::UserState here;
    here.user_id(user);
    here.present(true);
    here.is_new(true);
    here.name("Mei");
    here.emotion("neutral");
    here.is_active_user(true);
    here.stamp(nadine::SystemClock::instance().now());
    presence->write(here);
    std::this_thread::sleep_for(500ms);  // presence before speech, as vision's state precedes asr's words
    nadine::Utterance u;
    u.utterance_id("utt-mesh-fuzz-after");
    u.user_id(user);
    u.text("Hello! My name is Mei. How are you today?");
    u.confidence(1.0f);
    const auto now = nadine::SystemClock::instance().now();
    u.start(now);
    u.end(now);
    u.is_final(true);
    u.stamp(now);
    REQUIRE(utterances->write(u));
    bool answered = false;
    std::string answer;
    const auto until = std::chrono::steady_clock::now() + 120s;
    while (!answered && std::chrono::steady_clock::now() < until) {
      auto r = responses->wait_next(500ms);
      if (!r || r->utterance_id() != u.utterance_id()) continue;
      CHECK(r->user_id().to_string() == user);
      answer += r->text();
      answered = r->is_last_segment();
    }
    INFO(tail_of(log));
    CHECK(answered);
    CHECK(!answer.empty());
    bool turn_seen = false;
    const auto turn_until = std::chrono::steady_clock::now() + 30s;
    while (!turn_seen && std::chrono::steady_clock::now() < turn_until) {
      auto t = turns->wait_next(500ms);
      if (t && t->user_id().to_string() == user && t->text().find("My name is Mei") != std::string::npos) turn_seen = true;
    }
    CHECK(turn_seen);
    // Mei leaves: the agent ends the session (an event turn with session_end), and the store
    // closes its episode.
    here.present(false);
    here.is_active_user(false);
    here.stamp(nadine::SystemClock::instance().now());
    presence->write(here);
    bool ended = false;
    const auto end_until = std::chrono::steady_clock::now() + 90s;
    while (!ended && std::chrono::steady_clock::now() < end_until) {
      auto t = turns->wait_next(500ms);
      ended = t && t->user_id().to_string() == user && t->session_end();
    }
    CHECK(ended);
  }

  // The memory store took the turn under the whole id.
  {
    auto memory = nadine::memory::v1::Memory::NewStub(
        grpc::CreateChannel("127.0.0.1:50053", grpc::InsecureChannelCredentials()));
    bool stored = false;
    const auto until = std::chrono::steady_clock::now() + 30s;
    while (!stored && std::chrono::steady_clock::now() < until) {
      nadine::memory::v1::ListMemoriesRequest request;
      request.set_user_id(user);
      nadine::memory::v1::ListMemoriesResponse response;
      auto c = context_for(10s);
      if (memory->ListMemories(c.get(), request, &response).ok()) {
        for (const auto& seg : response.segments()) {
          stored = stored || (seg.user_id() == user && seg.text().find("My name is Mei") != std::string::npos);
        }
      }
      if (!stored) std::this_thread::sleep_for(500ms);
    }
    CHECK(stored);
  }

  const auto restarts = mesh.restarts();
  const auto gone = mesh.not_running();
  INFO(tail_of(log, 20000));
  for (const auto& [service, n] : restarts) {
    INFO(service);
    CHECK(n == 0);
  }
  CHECK(gone.empty());
  fs::remove_all(dir);
}
