#include "nadine/llm/retry_policy.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <regex>
#include <thread>

namespace nadine::llm {
namespace {

std::optional<std::string> header(const HeaderMap& headers, const std::string& name) {
  const auto it = headers.find(name);
  if (it == headers.end()) return std::nullopt;
  return it->second;
}

std::optional<double> parse_number(const std::string& text) {
  try {
    std::size_t used = 0;
    const double value = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(value)) return std::nullopt;
    return value;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::string trimmed(std::string text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  std::size_t start = 0;
  while (start < text.size() && std::isspace(static_cast<unsigned char>(text[start]))) ++start;
  return text.substr(start);
}

}  // namespace

FailureClass classify_http_failure(int status, const ApiError& error, const HeaderMap& headers) {
  FailureClass out;
  if (status == 429) {
    if (error.code == "insufficient_quota" || error.type == "insufficient_quota") {
      out.code = ErrorCode::kRejected;
      out.backend_unusable = true;
      return out;  // never retried: waiting does not buy quota
    }
    out.code = ErrorCode::kUnavailable;
    out.retryable = true;
  } else if (status == 408 || status == 409 || status >= 500) {
    out.code = status == 408 ? ErrorCode::kTimeout : ErrorCode::kUnavailable;
    out.retryable = true;
  } else if (status == 401 || status == 403) {
    out.code = ErrorCode::kRejected;
    out.configuration_error = true;
    out.backend_unusable = true;
  } else if (status == 404) {
    out.code = ErrorCode::kNotFound;
    out.configuration_error = true;
  } else {
    out.code = ErrorCode::kRejected;  // other 4xx: the request itself is wrong
  }
  if (const auto should = header(headers, "x-should-retry")) {
    const std::string value = trimmed(*should);
    if (value == "true") out.retryable = !out.backend_unusable;
    if (value == "false") out.retryable = false;
  }
  return out;
}

std::optional<Nanos> advised_retry_delay(const HeaderMap& headers, std::int64_t wall_now_seconds) {
  if (const auto ms = header(headers, "retry-after-ms")) {
    if (const auto value = parse_number(trimmed(*ms)); value && *value > 0) {
      return static_cast<Nanos>(*value * 1e6);
    }
  }
  if (const auto after = header(headers, "retry-after")) {
    const std::string text = trimmed(*after);
    if (const auto seconds = parse_number(text)) {
      if (*seconds > 0) return static_cast<Nanos>(*seconds * 1e9);
      return std::nullopt;
    }
    std::tm tm{};
    // IMF-fixdate, e.g. "Wed, 21 Oct 2015 07:28:00 GMT".
    if (strptime(text.c_str(), "%a, %d %b %Y %H:%M:%S", &tm) != nullptr) {
      const std::int64_t at = timegm(&tm);
      if (at > wall_now_seconds) return static_cast<Nanos>(at - wall_now_seconds) * kNanosPerSecond;
    }
  }
  return std::nullopt;
}

std::optional<Nanos> retry_hint_from_message(const std::string& message) {
  static const std::regex pattern(R"(try again in ([0-9]+(?:\.[0-9]+)?)\s*(ms|s)\b)", std::regex::icase);
  std::smatch match;
  if (!std::regex_search(message, match, pattern)) return std::nullopt;
  const double value = std::stod(match[1].str());
  if (value <= 0) return std::nullopt;
  const bool is_ms = match[2].str().size() == 2;
  return static_cast<Nanos>(value * (is_ms ? 1e6 : 1e9));
}

Nanos backoff_delay(int retry_number, const RetryPolicy& policy, double jitter) {
  const double base = static_cast<double>(policy.initial_delay) * std::pow(2.0, std::max(0, retry_number));
  const double capped = std::min(base, static_cast<double>(policy.max_delay));
  return static_cast<Nanos>(capped * (1.0 - 0.25 * std::clamp(jitter, 0.0, 1.0)));
}

bool RealSleeper::sleep_for(Nanos duration, const CancelToken& cancel) {
  // Slices, so a barge-in during a back-off is noticed within 10 ms.
  const auto end = std::chrono::steady_clock::now() + std::chrono::nanoseconds(duration);
  while (std::chrono::steady_clock::now() < end) {
    if (cancel.cancelled()) return false;
    const auto left = end - std::chrono::steady_clock::now();
    std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(left, std::chrono::milliseconds(10)));
  }
  return !cancel.cancelled();
}

RealSleeper& RealSleeper::instance() {
  static RealSleeper sleeper;
  return sleeper;
}

}  // namespace nadine::llm
