#include "nadine/spy/recording.h"

#include <algorithm>

namespace nadine::spy {

RecordingWriter::RecordingWriter(const std::string& path, const std::vector<std::string>& topics)
    : out_(path), started_(SystemClock::instance().now()) {
  if (!out_) return;
  nlohmann::json header = {{"nadine_recording", 1}, {"topics", topics}, {"started_unix_ns", wall_clock_now()}};
  out_ << header.dump() << "\n";
  out_.flush();
}

void RecordingWriter::write(const ReceivedSample& s) {
  nlohmann::json line = {{"t_ns", s.received_ns - started_}, {"source_ns", s.source_ns}, {"topic", s.topic}, {"sample", s.sample}};
  std::lock_guard lock(mutex_);
  out_ << line.dump() << "\n";
  out_.flush();  // a crash loses at most the line being written
  ++count_;
}

Result<Recording> read_recording(const std::string& path) {
  std::ifstream in(path);
  if (!in) return make_error(ErrorCode::kIo, "cannot open " + path);
  Recording r;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const std::exception& e) {
      return make_error(ErrorCode::kMalformed, path + ":" + std::to_string(number) + ": not JSON: " + e.what());
    }
    if (number == 1) {
      if (!j.contains("nadine_recording")) return make_error(ErrorCode::kMalformed, path + ":1: not a nadine recording");
      r.topics = j.value("topics", std::vector<std::string>{});
      continue;
    }
    if (!j.contains("topic") || !j.contains("sample") || !j.contains("t_ns"))
      return make_error(ErrorCode::kMalformed, path + ":" + std::to_string(number) + ": needs t_ns, topic and sample");
    r.samples.push_back({j["t_ns"].get<Nanos>(), j["topic"].get<std::string>(), j["sample"]});
  }
  std::stable_sort(r.samples.begin(), r.samples.end(), [](const auto& a, const auto& b) { return a.t_ns < b.t_ns; });
  return r;
}

long replay(const Recording& recording, CycloneBus& bus, double rate, std::chrono::milliseconds match_wait,
            const Clock& clock, const std::function<void(Nanos)>& sleep_until) {
  if (recording.samples.empty()) return 0;
  // Writers first, then a bounded wait for readers, so the first samples are not written to nobody.
  std::vector<std::string> topics;
  for (const auto& s : recording.samples) {
    if (std::find(topics.begin(), topics.end(), s.topic) == topics.end()) topics.push_back(s.topic);
  }
  for (const auto& t : topics) (void)bus.prepare_writer(t);
  const auto wait_end = std::chrono::steady_clock::now() + match_wait;
  for (const auto& t : topics) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(wait_end - std::chrono::steady_clock::now());
    if (left.count() > 0) bus.wait_for_readers(t, 1, left);
  }
  long sent = 0;
  const Nanos first = recording.samples.front().t_ns;
  const Nanos start = clock.now();
  for (const auto& s : recording.samples) {
    sleep_until(start + static_cast<Nanos>(static_cast<double>(s.t_ns - first) / rate));
    if (bus.publish(s.topic, s.sample)) ++sent;
  }
  return sent;
}

}  // namespace nadine::spy
