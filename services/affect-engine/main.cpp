// affect-engine: appraisals from dialogue/robot_response in, affect/state out (see README.md).
#include <filesystem>

#include "affect_adapter.h"
#include "nadine/affect/affect_config.h"
#include "nadine/affect/engine_state_io.h"
#include "nadine/common/log.h"
#include "nadine/dds/service_node.h"

int main(int argc, char** argv) {
  return nadine::dds::run_service(argc, argv, "affect-engine", [](nadine::dds::ServiceContext& ctx) {
    using namespace nadine::affect;
    const AffectConfig config = read_affect_config(ctx.config().child("affect"));  // ConfigError -> exit 2
    const Personality& p = config.personality;
    nadine::log::info("personality O={} C={} E={} A={} N={}; contagion {}; publish every {} ms", p.o, p.c,
                      p.e, p.a, p.n, config.contagion.enabled ? "on" : "off", config.publish_period_ms);
    nadine::log::info("model {} (hash {})", describe(config.model), settings_hash(config.model));
    auto adapter = AffectAdapter::create(ctx.participant(), config, nadine::SystemClock::instance());
    if (!adapter) {
      nadine::log::error("cannot start: {}", adapter.error().message);
      return 1;
    }
    // Continue where the last run stopped, if a state file is configured and fits this config.
    std::filesystem::path state_file;
    if (!config.state_file.empty()) {
      state_file = config.state_file;
      if (state_file.is_relative()) state_file = std::filesystem::path(ctx.data_dir()) / state_file;
      auto saved = load_state_file(state_file, settings_hash(config.model));
      if (saved) {
        const nadine::Status restored = (*adapter)->restore(*saved);
        if (restored) {
          nadine::log::info("resumed the affect state from {}", state_file.string());
        } else {
          nadine::log::warn("not resuming {}: {}", state_file.string(), restored.error().message);
        }
      } else if (saved.error().code != nadine::ErrorCode::kNotFound) {
        nadine::log::warn("not resuming {}: {}", state_file.string(), saved.error().message);
      }
    }
    ctx.activate();
    (*adapter)->run_until_stopped();
    if (!state_file.empty()) {
      const nadine::Status saved =
          save_state_file(state_file, (*adapter)->save_state(), settings_hash(config.model));
      if (!saved) nadine::log::error("cannot save the affect state: {}", saved.error().message);
    }
    nadine::log::info("stopping after {} inputs and {} published states", (*adapter)->inputs_received(),
                      (*adapter)->published());
    return 0;
  });
}
