#include "nadine/tool_hub/tool_hub.h"

#include <nlohmann/json.hpp>

#include "nadine/common/log.h"
#include "nadine/tool_hub/news_tool.h"
#include "nadine/tool_hub/sanitizer.h"
#include "nadine/tool_hub/weather_tool.h"
#include "nadine/tool_hub/web_search_tool.h"
#include "nadine/tool_hub/wikipedia_tool.h"

#include <exception>

namespace nadine::tool_hub {
namespace {

constexpr std::size_t kMaxContent = 2000;  // tools-apis.md §6: never over 2 KB

bool is_safe_url(const std::string& url) {
  if (url.rfind("https://", 0) != 0 && url.rfind("http://", 0) != 0) return false;
  return url.find_first_of(" \t\r\n<>\"") == std::string::npos && url.size() <= 500;
}

}  // namespace

std::string frame_tool_data(const std::string& tool, const std::string& content, const std::vector<Source>& sources) {
  std::string sources_line;
  for (const Source& s : sources) {
    // Short titles here: the full ones travel in `sources`, this line only attributes.
    std::string entry = cap_text(s.title.empty() ? s.provider : s.title, 80);
    if (!s.url.empty()) entry += " (" + s.url + ")";
    sources_line += (sources_line.empty() ? "" : "; ") + entry;
  }
  const std::string head = "<<TOOL_DATA tool=\"" + tool + "\">>\n";
  const std::string tail = "\n<</TOOL_DATA>>";
  std::string sources_text = sources_line.empty() ? "" : "\nSources: " + sources_line;
  if (sources_text.size() > 600) sources_text = cap_text(sources_text, 600);
  const std::size_t room = kMaxContent - head.size() - tail.size() - sources_text.size();
  return head + cap_text(content, room) + sources_text + tail;
}

namespace {
UpstreamLimits limits_of(const ToolsConfig& config) {
  UpstreamLimits limits;
  limits.connect_timeout = millis(config.connect_timeout_ms);
  limits.max_redirects = config.max_redirects;
  limits.max_body_bytes = static_cast<std::size_t>(config.max_body_bytes);
  return limits;
}
}  // namespace

ToolHub::ToolHub(ToolsConfig config, std::shared_ptr<http::Transport> http, const Clock& clock)
    : config_(std::move(config)),
      http_(std::move(http)),
      clock_(clock),
      upstream_(*http_, clock_, limits_of(config_), static_cast<std::size_t>(config_.cache_entries)) {
  log::register_secret(config_.web_search.brave_api_key);
  log::register_secret(config_.news.newsapi_key);
  tools_.push_back(std::make_unique<WeatherTool>(config_.weather, upstream_));
  tools_.push_back(std::make_unique<WikipediaTool>(config_.wikipedia, upstream_));
  tools_.push_back(std::make_unique<WebSearchTool>(config_.web_search, upstream_));
  tools_.push_back(std::make_unique<NewsTool>(config_.news, upstream_));
}

std::vector<ToolDefinition> ToolHub::list() const {
  std::vector<ToolDefinition> out;
  for (const auto& tool : tools_) out.push_back(tool->definition());
  return out;
}

InvokeResult ToolHub::invoke(const std::string& name, const std::string& arguments_json) noexcept {
  const Nanos start = clock_.now();
  InvokeResult result;
  try {
    Tool* tool = nullptr;
    for (const auto& t : tools_) {
      if (t->definition().name == name) tool = t.get();
    }
    ToolOutput out;
    if (!tool) {
      std::string names;
      for (const auto& t : tools_) names += (names.empty() ? "" : ", ") + t->definition().name;
      out = ToolOutput::failure(ToolError::kBadArguments,
                                "There is no tool called \"" + sanitize_field(name, 60) + "\"; the tools are " + names + ".");
    } else if (!arguments_json.empty() && !nlohmann::json::parse(arguments_json, nullptr, false).is_object()) {
      // The request is wrong whatever the tool's state: say so before "offline", which would send
      // the caller to retry later with the same broken arguments.
      out = ToolOutput::failure(ToolError::kBadArguments, "The arguments of " + tool->definition().name +
                                                              " must be a JSON object, like {\"location\": \"Geneva\"}.");
    } else if (!tool->enabled()) {
      out = ToolOutput::failure(ToolError::kOffline, tool->offline_sentence());
    } else {
      out = tool->run(arguments_json);
    }
    result.error = error_code(out.error);
    result.cached = out.cached;
    for (const Source& s : out.sources) {
      Source clean{sanitize_field(s.title, 200), is_safe_url(s.url) ? s.url : "", sanitize_field(s.provider, 80)};
      if (!clean.title.empty() || !clean.url.empty()) result.sources.push_back(std::move(clean));
    }
    if (out.error == ToolError::kNone) {
      result.content = frame_tool_data(name, out.content, result.sources);
    } else {
      // Our own sentence, but it may quote upstream text (a GDELT error): sanitised like the rest.
      result.content = sanitize_field(out.content, 400);
    }
  } catch (const std::exception& e) {
    log::error("tool {} failed unexpectedly: {}", name, e.what());
    result = InvokeResult{};
    result.error = error_code(ToolError::kUpstreamError);
    result.content = "The tool failed unexpectedly; try again later.";
  } catch (...) {
    result = InvokeResult{};
    result.error = error_code(ToolError::kUpstreamError);
    result.content = "The tool failed unexpectedly; try again later.";
  }
  result.elapsed_ms = to_millis(clock_.now() - start);
  return result;
}

ToolsConfig tools_config_from_file(const std::string& path) {
  // No file: the defaults, still with NADINE__tools__* environment overrides.
  ConfigNode root = path.empty() ? ConfigNode::parse("{}", "<defaults>", true) : ConfigNode::load_file(path);
  ConfigNode section = root.child("tools");
  for (const std::string& key : root.keys()) {
    if (key != "tools") root.skip(key);
  }
  ToolsConfig config = read_tools_config(section);
  apply_tool_environment(config);
  return config;
}

}  // namespace nadine::tool_hub
