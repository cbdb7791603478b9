// tool-hub: serves nadine.tools.v1.Tools (weather, wikipedia, web_search, news), with the 2 Hz
// heartbeat on system/heartbeat.
//   tool-hub [--config FILE] [--domain N] [--log-level L] [--check-config] [--listen HOST:PORT]
// Environment: NADINE_SEARXNG_URL, BRAVE_API_KEY, NEWSAPI_KEY, NADINE__tools__* overrides.
#include "nadine/common/clock.h"
#include "nadine/common/log.h"
#include "nadine/dds/service_node.h"
#include "nadine/tool_hub/tool_hub.h"
#include "nadine/tool_hub/tool_hub_adapter.h"

#include <CLI/CLI.hpp>
#include <string>

int main(int argc, char** argv) {
  std::string listen;  // --listen HOST:PORT overrides tools.listen
  return nadine::dds::run_service(
      argc, argv, "tool-hub",
      [&listen](nadine::dds::ServiceContext& ctx) {
    nadine::tool_hub::ToolsConfig config = nadine::tool_hub::read_tools_config(ctx.config().child("tools"));
    nadine::tool_hub::apply_tool_environment(config);
    if (!listen.empty()) config.listen = listen;

    const std::shared_ptr<nadine::http::Transport> client =
        nadine::http::make_curl_transport({nadine::tool_hub::tool_hub_user_agent(NADINE_TOOLS_VERSION, config.contact)});
    nadine::tool_hub::ToolHub hub(config, client, nadine::SystemClock::instance());

    nadine::log::info("config: listen={} user-agent='{}' weather={} ({}) wikipedia={} web_search={}{}{} news={}{}",
                      config.listen, client->user_agent(), config.weather.enabled, config.weather.provider,
                      config.wikipedia.enabled, config.web_search.enabled,
                      config.web_search.searxng_url.empty() ? "" : " searxng=" + config.web_search.searxng_url,
                      config.web_search.brave_api_key.empty() ? "" : " brave=on", config.news.enabled,
                      config.news.newsapi_key.empty() ? "" : " newsapi=on");
    for (const auto& d : hub.list()) nadine::log::info("tool {}: {}", d.name, d.enabled ? "enabled" : "offline");
    ctx.activate();  // with --check-config: exits here

    auto server = nadine::tool_hub::start_tools_server(hub, config.listen);
    if (!server) {
      nadine::log::error("{}", server.error().describe());
      return 1;
    }
    nadine::log::info("serving nadine.tools.v1.Tools on port {}", server->port);
    ctx.spin({}, std::chrono::milliseconds(500));
    server->server->shutdown(std::chrono::seconds(2));
    nadine::log::info("stopped");
    return 0;
      },
      [&listen](CLI::App& app) {
        app.add_option("--listen", listen, "HOST:PORT to serve on (default: tools.listen; port 0: one the OS picks)")
            ->type_name("HOST:PORT");
      });
}
