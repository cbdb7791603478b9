#pragma once
// Service lifecycle, after ros2_control: unconfigured -> inactive (configured) -> active ->
// inactive -> finalized. SIGINT/SIGTERM request a stop that the main loop observes.
#include <chrono>
#include <cstdint>
#include <string>

namespace nadine {

enum class LifecycleState : std::uint8_t {
  kUnconfigured = 0,
  kInactive = 1,
  kActive = 2,
  kFinalized = 3,
  kError = 4,
};

const char* to_string(LifecycleState state);

// Installs SIGINT/SIGTERM handlers that set the stop flag (async-signal-safe).
void install_stop_handlers();
bool stop_requested();
void request_stop();
// Waits up to `timeout` for a stop request; true if one came.
bool wait_for_stop(std::chrono::milliseconds timeout);

}  // namespace nadine
