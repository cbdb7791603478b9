// agent: the SoR-ReAct dialogue manager on the mesh.
#include "agent_adapter.h"
#include "nadine/agent/grpc_ports.h"
#include "nadine/common/log.h"
#include "nadine/dds/service_node.h"

int main(int argc, char** argv) {
  return nadine::dds::run_service(argc, argv, "agent", [](nadine::dds::ServiceContext& ctx) {
    nadine::agent::AgentConfig config = nadine::agent::read_agent_config(ctx.config().child("agent"));
    if (config.robot_name == "Nadine") config.robot_name = ctx.robot().name;
    auto llm = nadine::agent::make_grpc_llm(config.llm_address);
    auto tools = nadine::agent::make_grpc_tools(config.tools_address);
    auto memory = nadine::agent::make_grpc_memory(config.memory_address);
    ctx.config_read();  // --check-config ends here: no journal is opened by a check
    auto adapter = nadine::agent::AgentAdapter::create(ctx.participant(), config, *llm, *tools, *memory, ctx.data_dir());
    if (!adapter) {
      nadine::log::error("cannot start: {}", adapter.error().message);
      return 1;
    }
    // Active once its reader of perception/utterance exists: nadine say and chat wait for this.
    ctx.activate();
    nadine::log::info("llm {}, tools {}, memory {}; tools {}, memory {}, knowledge {}, affect {}; contextualise {}, journal {} turns",
                      config.llm_address, config.tools_address, config.memory_address, config.use_tools ? "on" : "off",
                      config.use_memory ? "on" : "off", config.use_knowledge ? "on" : "off", config.use_affect ? "on" : "off",
                      config.contextualise, config.journal_turns);
    ctx.spin([&] { (*adapter)->tick(); }, std::chrono::milliseconds(500));
    return 0;
  });
}
