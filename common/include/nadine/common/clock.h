#pragma once
// Time is injected: logic takes a Clock, services pass the SystemClock, tests a ManualClock.
#include <atomic>
#include <chrono>
#include <cstdint>

namespace nadine {

// Nanoseconds on a monotonic time line (the steady clock for SystemClock).
using Nanos = std::int64_t;

constexpr Nanos kNanosPerMilli = 1'000'000;
constexpr Nanos kNanosPerSecond = 1'000'000'000;
constexpr Nanos millis(std::int64_t ms) { return ms * kNanosPerMilli; }
constexpr double to_millis(Nanos ns) { return static_cast<double>(ns) / 1e6; }
constexpr double to_seconds(Nanos ns) { return static_cast<double>(ns) / 1e9; }

class Clock {
 public:
  virtual ~Clock() = default;
  virtual Nanos now() const = 0;
};

class SystemClock final : public Clock {
 public:
  Nanos now() const override {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  static SystemClock& instance() {
    static SystemClock clock;
    return clock;
  }
};

// Wall-clock time (Unix epoch), for stamps that people and databases read.
inline Nanos wall_clock_now() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// A clock that moves only when told to. Thread safe, so a test can advance it while a service reads.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(Nanos start = 0) : now_(start) {}
  Nanos now() const override { return now_.load(); }
  void set(Nanos t) { now_.store(t); }
  void advance(Nanos dt) { now_.fetch_add(dt); }
  void advance_ms(std::int64_t ms) { advance(millis(ms)); }

 private:
  std::atomic<Nanos> now_;
};

}  // namespace nadine
