#pragma once
// Recordings: JSON lines. The first line is a header {"nadine_recording":1, "topics":[...],
// "started_unix_ns":...}; every other line is one sample {"t_ns": receive time relative to the
// start, "source_ns": the writer's timestamp, "topic": ..., "sample": {...}}.
#include <cstdio>
#include <fstream>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "nadine/common/clock.h"
#include "nadine/common/result.h"
#include "nadine/spy/cyclone_bus.h"

namespace nadine::spy {

class RecordingWriter {
 public:
  RecordingWriter(const std::string& path, const std::vector<std::string>& topics);
  bool ok() const { return static_cast<bool>(out_); }
  void write(const ReceivedSample& sample);  // thread safe
  long count() const { return count_; }

 private:
  std::mutex mutex_;
  std::ofstream out_;
  Nanos started_ = 0;
  long count_ = 0;
};

struct RecordedSample {
  Nanos t_ns = 0;
  std::string topic;
  nlohmann::json sample;
};

struct Recording {
  std::vector<std::string> topics;
  std::vector<RecordedSample> samples;  // in time order
};

Result<Recording> read_recording(const std::string& path);

// Republishes with the recorded inter-arrival times divided by `rate`; `sleep_until` waits on the
// injected clock. Waits up to `match_wait` for readers of each topic first. Returns samples sent.
long replay(const Recording& recording, CycloneBus& bus, double rate, std::chrono::milliseconds match_wait,
            const Clock& clock, const std::function<void(Nanos)>& sleep_until);

}  // namespace nadine::spy
