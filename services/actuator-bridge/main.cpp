// actuator-bridge: control/animation_frame + control/estop in, limited joint commands out over
// serial (Maestro, DYNAMIXEL 2.0, Nadine framed protocol), control/actuator_state out. README.md.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

#include "actuator_adapter.h"
#include "nadine/common/log.h"
#include "nadine/dds/service_node.h"
#include "nadine/realtime/tick_loop.h"

namespace {

// A relative rig_file is looked up beside the repository of the config file, then in the source tree.
std::string resolve_rig_file(const std::string& rig_file, const std::string& config_path) {
  namespace fs = std::filesystem;
  if (fs::path(rig_file).is_absolute()) return rig_file;
  std::vector<fs::path> candidates;
  const fs::path config_dir = fs::absolute(config_path).parent_path();
  candidates.push_back(config_dir.parent_path() / rig_file);  // <repo>/configs/default.yaml
  candidates.push_back(config_dir / rig_file);
  candidates.push_back(fs::path(NADINE_SOURCE_DIR) / rig_file);
  candidates.push_back(fs::current_path() / rig_file);
  for (const fs::path& p : candidates) {
    if (fs::exists(p)) return p.string();
  }
  return (fs::path(NADINE_SOURCE_DIR) / rig_file).string();
}

}  // namespace

int main(int argc, char** argv) {
  return nadine::dds::run_service(argc, argv, "actuator-bridge", [](nadine::dds::ServiceContext& ctx) {
    using namespace nadine;
    using namespace nadine::actuator;
    const BridgeConfig config = read_bridge_config(ctx.config().child("actuators"));  // ConfigError -> exit 2
    const std::string rig_file = resolve_rig_file(config.rig_file, ctx.config_path());
    RigConfig rig = load_rig_file(rig_file);
    log::info("rig {} from {}: {} joints on {} controllers; tick {} Hz, hold after {} ms, safe pose after {} ms, "
              "e-stop {} / resume {}",
              rig.robot, rig_file, rig.joints.size(), rig.controllers.size(), config.tick_hz, config.hold_after_ms,
              config.safe_after_ms, config.estop_mode, config.estop_resume);
    for (const ControllerConfig& c : rig.controllers) {
      log::info("controller {}: {} on {} at {} baud", c.name, to_string(c.protocol), c.port, c.baud);
    }
    for (const std::string& note : rig.notes) log::warn("rig: {}", note);
    ctx.config_read();  // --check-config ends here: the config and the rig file are read, no serial port opened

    ActuatorBridge bridge(std::move(rig), config, SystemClock::instance());
    auto adapter = ActuatorAdapter::create(ctx.participant(), bridge);
    if (!adapter) {
      log::error("cannot start: {}", adapter.error().message);
      return 1;
    }
    if (auto s = bridge.configure(); !s) {
      log::error("configure: {}", s.error().message);
      return 1;
    }
    ctx.set_state(LifecycleState::kInactive);
    if (auto s = bridge.activate(); !s) {
      log::error("activate: {}", s.error().message);
      return 1;
    }
    ctx.activate();

    // The servo loop runs on its own timer (libs/realtime), never on frame arrival: a missing frame
    // never stalls the bus. Late ticks are skipped, never caught up, so commands never bunch up.
    // With realtime_priority it runs under SCHED_FIFO (the bridge's lock inherits priority).
    const Nanos state_period = static_cast<Nanos>(1e9 / config.state_hz);
    Nanos next_state = 0;
    std::atomic<bool> stopping{false}, stopped{false};
    realtime::TickLoop loop(
        static_cast<Nanos>(1e9 / config.tick_hz),
        [&](Nanos now) {
          if (stopped.load()) return;
          const actuator::ActuatorState state = bridge.tick();
          if (stopping.load() && state.lifecycle != LifecycleState::kActive) {
            stopped.store(true);
            return;
          }
          if (now >= next_state) {
            (void)(*adapter)->publish(state);
            next_state = now + state_period;
          }
        },
        config.realtime_priority);
    if (auto s = loop.start(); !s) log::warn("servo loop at normal priority: {}", s.error().message);
    ctx.spin();  // until SIGINT/SIGTERM
    log::info("stopping: easing to the safe pose");
    (void)bridge.deactivate();
    stopping.store(true);
    // The ramp ends on its own (deactivate_timeout_ms bounds it inside the bridge); this bound only
    // keeps a wedged bus from hanging the process.
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(config.deactivate_timeout_ms + 1000);
    while (!stopped.load() && std::chrono::steady_clock::now() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    loop.stop();
    if (!stopped.load()) log::warn("the safe-pose ramp did not finish in time; powering off anyway");
    const actuator::ActuatorState last = bridge.tick();
    (void)(*adapter)->publish(last);
    bridge.shutdown();
    ctx.set_state(LifecycleState::kFinalized);
    const SupervisorStats stats = bridge.supervisor_stats();
    log::info("stopped after {} frames ({} out of order, {} ignored, {} non-finite values)", stats.frames_accepted,
              stats.frames_out_of_order, stats.frames_ignored, stats.values_rejected);
    return 0;
  });
}
