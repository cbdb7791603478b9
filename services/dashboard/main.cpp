// dashboard: the robot's state in a browser on 127.0.0.1 (see README.md). Subscribes the mesh,
// serves the page, the JSON snapshot and the SSE stream.
#include "dashboard_adapter.h"
#include "nadine/common/log.h"
#include "nadine/dashboard/dashboard_server.h"
#include "nadine/dds/service_node.h"

int main(int argc, char** argv) {
  return nadine::dds::run_service(argc, argv, "dashboard", [](nadine::dds::ServiceContext& ctx) {
    using namespace nadine::dashboard;
    const DashboardConfig config = read_dashboard_config(ctx.config().child("dashboard"));  // ConfigError -> exit 2
    ctx.config_read();  // --check-config ends here: the port is not bound
    DashboardState state(config, nadine::SystemClock::instance());
    FaceCrops crops(nadine::SystemClock::instance());
    auto adapter = DashboardAdapter::create(ctx.participant(), state, &crops);
    if (!adapter) {
      nadine::log::error("cannot subscribe: {}", adapter.error().message);
      return 1;
    }
    auto server = DashboardServer::start(state, *parse_listen_address(config.listen), &crops);
    if (!server) {
      nadine::log::error("{}", server.error().message);
      return 1;
    }
    nadine::log::info("dashboard at {}", (*server)->url());
    ctx.activate();
    // The tick flushes throttled face frames and emits the periodic health event.
    ctx.spin([&] { state.tick(); }, std::chrono::milliseconds(20));
    (*server)->stop();
    return 0;
  });
}
