// memory-store: the Memory gRPC service and the dialogue/turn ingestion over DDS.
#include <chrono>
#include <filesystem>

#include "memory_dds_adapter.h"
#include "nadine/common/log.h"
#include "nadine/dds/service_node.h"
#include "nadine/memory/memory_grpc_service.h"
#include "nadine/rpc/grpc_server.h"

int main(int argc, char** argv) {
  return nadine::dds::run_service(argc, argv, "memory-store", [](nadine::dds::ServiceContext& ctx) {
    using namespace nadine;
    auto node = ctx.config().child("memory");
    memory::MemoryConfig config = memory::read_memory_config(node);
    ctx.config_read();  // --check-config ends here: the store is not opened, the port not bound
    if (std::filesystem::path(config.data_dir).is_relative())
      config.data_dir = (std::filesystem::path(ctx.data_dir()) / config.data_dir).string();
    log::info("memory config: data_dir {}, embedder {}, k {}, fusion {}, windows {}/{}", config.data_dir,
              config.embedder, config.k, config.fusion, config.window_messages, config.overlap_messages);
    auto store = memory::MemoryStore::open(config);
    if (!store) {
      log::error("{}", store.error().message);
      return 1;
    }
    memory::MemoryGrpcService service(**store);
    rpc::ServerOptions server_options;
    server_options.listen = config.listen;
    server_options.listen_key = "memory.listen";
    auto server = rpc::GrpcServer::start(server_options, {&service});
    if (!server) {
      log::error("gRPC server on {}: {}", config.listen, server.error().message);
      return 1;
    }
    log::info("Memory gRPC service on {}", (*server)->address());
    auto adapter = memory::MemoryDdsAdapter::create(ctx.participant(), **store);
    if (!adapter) {
      log::error("DDS adapter: {}", adapter.error().message);
      return 1;
    }
    ctx.activate();
    auto last_snapshot = std::chrono::steady_clock::now();
    ctx.spin(
        [&] {
          if (auto idle = (*store)->close_idle_sessions(); !idle) log::warn("closing idle sessions: {}", idle.error().message);
          if (std::chrono::steady_clock::now() - last_snapshot > std::chrono::seconds(60)) {
            if (auto st = (*store)->snapshot_all(); !st) log::warn("snapshot: {}", st.error().message);
            last_snapshot = std::chrono::steady_clock::now();
          }
        },
        std::chrono::milliseconds(1000));
    (*server)->shutdown();
    adapter->reset();
    if (auto st = (*store)->close(); !st) log::warn("close: {}", st.error().message);
    return 0;
  });
}
