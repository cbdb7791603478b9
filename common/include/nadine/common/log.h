#pragma once
// Logging facade over spdlog, kept out of headers because spdlog's formatting is expensive to
// compile. Messages carry the service name; registered secrets are masked in every line.
#include <fmt/core.h>

#include <string>
#include <string_view>

namespace nadine::log {

enum class Level { kTrace, kDebug, kInfo, kWarn, kError, kOff };

// Sets the service name prefix and the level: `level` ("trace".."off"), else NADINE_LOG_LEVEL, else info.
void init(const std::string& service, const std::string& level = "");
void set_level(Level level);
Level parse_level(std::string_view text);  // throws std::invalid_argument naming the text
bool enabled(Level level);

// Any later log line containing `secret` shows "***" instead. Empty strings are ignored.
void register_secret(const std::string& secret);
std::string mask_secrets(std::string text);

void write(Level level, std::string_view message);

template <class... Args>
void trace(fmt::format_string<Args...> f, Args&&... args) {
  if (enabled(Level::kTrace)) write(Level::kTrace, fmt::format(f, std::forward<Args>(args)...));
}
template <class... Args>
void debug(fmt::format_string<Args...> f, Args&&... args) {
  if (enabled(Level::kDebug)) write(Level::kDebug, fmt::format(f, std::forward<Args>(args)...));
}
template <class... Args>
void info(fmt::format_string<Args...> f, Args&&... args) {
  if (enabled(Level::kInfo)) write(Level::kInfo, fmt::format(f, std::forward<Args>(args)...));
}
template <class... Args>
void warn(fmt::format_string<Args...> f, Args&&... args) {
  if (enabled(Level::kWarn)) write(Level::kWarn, fmt::format(f, std::forward<Args>(args)...));
}
template <class... Args>
void error(fmt::format_string<Args...> f, Args&&... args) {
  if (enabled(Level::kError)) write(Level::kError, fmt::format(f, std::forward<Args>(args)...));
}

}  // namespace nadine::log
