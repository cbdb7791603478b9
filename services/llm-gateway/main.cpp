// llm-gateway: serves nadine.llm.v1.Llm over the configured backend (openai or reflex), with the
// 2 Hz heartbeat on system/heartbeat.
//   llm-gateway [--config FILE] [--domain N] [--log-level L] [--check-config] [--listen HOST:PORT]
// Environment: NADINE_LLM_URL, NADINE_LLM_KEY or OPENAI_API_KEY, NADINE_LLM_MODEL.
#include <CLI/CLI.hpp>
#include <string>

#include "nadine/common/log.h"
#include "nadine/dds/service_node.h"
#include "nadine/llm/backend_factory.h"
#include "nadine/llm/llm_config.h"
#include "nadine/llm/llm_service_adapter.h"

int main(int argc, char** argv) {
  std::string listen;  // --listen HOST:PORT overrides llm.listen
  return nadine::dds::run_service(
      argc, argv, "llm-gateway",
      [&listen](nadine::dds::ServiceContext& ctx) {
    nadine::ConfigNode section = ctx.config().child("llm");
    // The reflex brain introduces itself with the robot's name unless its section says otherwise.
    const bool named = section.child("reflex").has("robot_name");
    nadine::llm::LlmConfig config = nadine::llm::read_llm_config(section);
    if (!named) config.reflex.robot_name = ctx.robot().name;
    if (!listen.empty()) config.listen = listen;
    nadine::llm::apply_environment(config, nadine::llm::process_environment());
    auto backend = nadine::llm::make_backend(config);
    nadine::log::info("config: backend={} listen={} fallback_to_reflex={} base_url={} api={} model={} key={}",
                      config.backend, config.listen, config.fallback_to_reflex,
                      config.openai.base_url.empty() ? "-" : config.openai.base_url, config.openai.api,
                      config.openai.model, config.openai.api_key.empty() ? "unset" : "set");
    ctx.activate();  // with --check-config: exits here

    auto server = nadine::llm::start_llm_server(config.listen, backend);
    if (!server) {
      nadine::log::error("{}", server.error().describe());
      return 1;
    }
    nadine::log::info("serving nadine.llm.v1.Llm on {}, backend {}", server->server->address(), backend->name());
    ctx.spin({}, std::chrono::milliseconds(500));
    server->shutdown();
    const auto s = backend->stats();
    nadine::log::info(
        "stopped: calls={} errors={} retries={} cancelled={} fallbacks={} tokens in/out={}/{} mean first token {:.1f} ms",
        s.calls, s.errors, s.retries, s.cancelled, s.fallbacks, s.prompt_tokens, s.completion_tokens,
        s.mean_first_token_ms());
    return 0;
      },
      [&listen](CLI::App& app) {
        app.add_option("--listen", listen, "HOST:PORT to serve on (default: llm.listen; port 0: one the OS picks)")
            ->type_name("HOST:PORT");
      });
}
