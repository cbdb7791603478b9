#include "nadine/common/log.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace nadine::log {
namespace {

std::mutex g_mutex;
std::shared_ptr<spdlog::logger> g_logger;
std::vector<std::string> g_secrets;
std::atomic<int> g_level{static_cast<int>(Level::kInfo)};

spdlog::level::level_enum to_spdlog(Level level) {
  switch (level) {
    case Level::kTrace: return spdlog::level::trace;
    case Level::kDebug: return spdlog::level::debug;
    case Level::kInfo: return spdlog::level::info;
    case Level::kWarn: return spdlog::level::warn;
    case Level::kError: return spdlog::level::err;
    case Level::kOff: return spdlog::level::off;
  }
  return spdlog::level::info;
}

std::shared_ptr<spdlog::logger> logger() {
  std::lock_guard lock(g_mutex);
  if (!g_logger) {
    // Logs go to stderr so that stdout stays free for a program's own output (JSON lines, etc.).
    g_logger = spdlog::stderr_color_mt("nadine");
    g_logger->set_pattern("%Y-%m-%d %H:%M:%S.%e %^%-5l%$ [nadine] %v");
    g_logger->set_level(spdlog::level::trace);
  }
  return g_logger;
}

}  // namespace

Level parse_level(std::string_view text) {
  if (text == "trace") return Level::kTrace;
  if (text == "debug") return Level::kDebug;
  if (text == "info") return Level::kInfo;
  if (text == "warn" || text == "warning") return Level::kWarn;
  if (text == "error") return Level::kError;
  if (text == "off") return Level::kOff;
  throw std::invalid_argument("unknown log level '" + std::string(text) + "' (trace, debug, info, warn, error, off)");
}

void init(const std::string& service, const std::string& level) {
  auto l = logger();
  {
    std::lock_guard lock(g_mutex);
    l->set_pattern("%Y-%m-%d %H:%M:%S.%e %^%-5l%$ [" + service + "] %v");
  }
  std::string chosen = level;
  if (chosen.empty()) {
    if (const char* env = std::getenv("NADINE_LOG_LEVEL")) chosen = env;
  }
  set_level(chosen.empty() ? Level::kInfo : parse_level(chosen));
}

void set_level(Level level) { g_level.store(static_cast<int>(level)); }

bool enabled(Level level) { return static_cast<int>(level) >= g_level.load() && level != Level::kOff; }

void register_secret(const std::string& secret) {
  if (secret.empty()) return;
  std::lock_guard lock(g_mutex);
  g_secrets.push_back(secret);
}

std::string mask_secrets(std::string text) {
  std::lock_guard lock(g_mutex);
  for (const auto& secret : g_secrets) {
    for (std::size_t at = text.find(secret); at != std::string::npos; at = text.find(secret, at + 3)) {
      text.replace(at, secret.size(), "***");
    }
  }
  return text;
}

void write(Level level, std::string_view message) {
  logger()->log(to_spdlog(level), "{}", mask_secrets(std::string(message)));
}

}  // namespace nadine::log
