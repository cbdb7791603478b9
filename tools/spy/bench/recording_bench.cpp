// nadine-bench-recording (`nadine bench recording`): how fast the spy's recorders take a robot's
// traffic, MCAP against JSON lines, in one run on the same samples. A synthetic "second of the
// robot" is repeated: 10 camera frames (640x480 JPEG-sized, random bytes), 50 microphone chunks,
// 50 animation frames, 2 affect states, 1 utterance. Each sample is serialized once beforehand
// (the CDR bytes the spy would receive); the timed part is what the recorder does per sample:
//   mcap          McapRecorder without views: the bytes into zstd chunks
//   mcap-lz4      the same into lz4 chunks (`--compression lz4`)
//   mcap-none     the same, uncompressed chunks (`--compression none`)
//   mcap+views    as `nadine spy record` does: plus the JSON conversion of video frames and the
//                 foxglove.CompressedImage view
//   jsonl         the JSON conversion of every sample (as the bus does for it) and one line each
// Prints input MB/s (CDR bytes in) by wall and by CPU time (the machine may be shared), samples/s
// and the file size.
//
// usage: nadine-bench-recording [--seconds N] [--dir DIR]
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "nadine/dds/topics.h"
#include "nadine/recording/json_lines.h"
#include "nadine/spy/mcap_recorder.h"
#include "nadine/spy/type_registry.h"

using nlohmann::json;
namespace spy = nadine::spy;
namespace ndds = nadine::dds;

namespace {

struct Prepared {
  std::string topic;
  const spy::TypeEntry* type;
  void* c_sample;  // the idlc struct, for the JSON conversion the bus would do
  std::string cdr;
  std::int64_t stamp;
};

std::string serialize(const spy::TypeEntry& type, const void* sample) {
  dds_ostream_t os;
  dds_ostream_init(&os, 0, 1);
  dds_stream_write(&os, static_cast<const char*>(sample), type.descriptor->m_ops);
  std::string out("\x00\x01\x00\x00", 4);  // CDR_LE
  out.append(reinterpret_cast<const char*>(os.m_buffer), os.m_index);
  dds_ostream_fini(&os);
  return out;
}

std::vector<Prepared> prepare(int seconds) {
  std::mt19937 random(42);
  std::vector<Prepared> out;
  auto add = [&](const ndds::TopicSpec& spec, const json& j, std::int64_t t) {
    const spy::TypeEntry* type = spy::find_type(std::string(spec.type_name));
    void* c = std::calloc(1, type->size);
    type->from_json(j, c);
    out.push_back({std::string(spec.name), type, c, serialize(*type, c), t});
  };
  std::string jpeg(40000, '\0');
  std::vector<int> pcm(320);
  json channels = json::array();
  for (int c = 0; c < 20; ++c) channels.push_back({{"name", "channel_" + std::to_string(c)}, {"value", 0.5}});
  const std::int64_t t0 = 1'700'000'000'000'000'000;
  for (int s = 0; s < seconds; ++s) {
    for (int k = 0; k < 50; ++k) {
      const std::int64_t t = t0 + s * 1'000'000'000LL + k * 20'000'000LL;
      if (k % 5 == 0) {
        for (auto& b : jpeg) b = static_cast<char>(random());
        add(ndds::topics::kVideoFrame,
            {{"camera_id", 0},
             {"seq", s * 10 + k / 5},
             {"width", 640},
             {"height", 480},
             {"encoding", "jpeg"},
             {"data", spy::encode_base64(reinterpret_cast<const unsigned char*>(jpeg.data()), jpeg.size())}},
            t);
      }
      for (auto& v : pcm) v = static_cast<int>(random() % 2000) - 1000;
      add(ndds::topics::kAudioChunk,
          {{"mic_id", 0}, {"seq", s * 50 + k}, {"sample_rate", 16000}, {"channels", 1}, {"samples", pcm}}, t);
      add(ndds::topics::kAnimationFrame, {{"seq", s * 50 + k}, {"stamp", t}, {"channels", channels}}, t);
      if (k % 25 == 0)
        add(ndds::topics::kAffectState,
            {{"stamp", t}, {"mood", {{"pad", {{"p", 0.2}, {"a", 0.1}, {"d", 0.3}}}, {"octant", "Relaxed"}}}},
            t);
      if (k == 10)
        add(ndds::topics::kUtterance,
            {{"utterance_id", "u" + std::to_string(s)},
             {"text", "hello there, how are you today?"},
             {"is_final", true}},
            t);
    }
  }
  return out;
}

struct Result {
  double seconds;      // wall
  double cpu_seconds;  // this thread's CPU time: what the recorder costs, whatever else runs
  std::uintmax_t file_bytes;
};

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) / 1e9;
}

void report(const char* name, const Result& r, std::size_t samples, double input_mb) {
  std::printf("%-11s wall %7.3f s %7.1f MB/s | cpu %7.3f s %7.1f MB/s %8.0f samples/s | file %6.1f MB\n",
              name, r.seconds, input_mb / r.seconds, r.cpu_seconds, input_mb / r.cpu_seconds,
              static_cast<double>(samples) / r.cpu_seconds, static_cast<double>(r.file_bytes) / 1e6);
}

Result run_mcap(const std::vector<Prepared>& samples, const std::vector<std::string>& topics,
                const std::string& path, bool views,
                nadine::recording::mcap::Compression compression = nadine::recording::mcap::Compression::kZstd) {
  spy::McapRecorderOptions options;
  options.views = views;
  options.writer.compression = compression;
  auto rec = spy::McapRecorder::open(path, topics, options).value();
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = thread_cpu_seconds();
  for (const auto& p : samples) {
    spy::ReceivedSample s;
    s.topic = p.topic;
    s.cdr = p.cdr;
    s.received_unix_ns = p.stamp;
    s.source_ns = p.stamp;
    if (rec->delivery_for(p.topic) == spy::Delivery::kBoth) s.sample = p.type->to_json(p.c_sample);
    if (!rec->write(s)) std::abort();
  }
  if (!rec->close()) std::abort();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return {secs, thread_cpu_seconds() - cpu_start, std::filesystem::file_size(path)};
}

Result run_jsonl(const std::vector<Prepared>& samples, const std::vector<std::string>& topics,
                 const std::string& path) {
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = thread_cpu_seconds();
  {
    nadine::recording::JsonLinesWriter writer(path, topics);
    for (const auto& p : samples) writer.write({p.topic, p.type->to_json(p.c_sample), p.stamp, p.stamp});
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return {secs, thread_cpu_seconds() - cpu_start, std::filesystem::file_size(path)};
}

}  // namespace

int main(int argc, char** argv) {
  int seconds = 60;
  std::string dir = std::filesystem::temp_directory_path().string();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seconds" && i + 1 < argc)
      seconds = std::atoi(argv[++i]);
    else if (a == "--dir" && i + 1 < argc)
      dir = argv[++i];
    else {
      std::fprintf(stderr, "usage: nadine-bench-recording [--seconds N] [--dir DIR]\n");
      return 2;
    }
  }
  if (seconds <= 0) return 2;
  const auto samples = prepare(seconds);
  std::size_t bytes = 0;
  for (const auto& p : samples) bytes += p.cdr.size();
  const double mb = static_cast<double>(bytes) / 1e6;
  const std::vector<std::string> topics = {"sensor/video_frame", "sensor/audio_chunk",
                                           "control/animation_frame", "affect/state", "perception/utterance"};
  std::printf("%zu samples (%d s of robot traffic), %.1f MB of CDR in; files in %s\n", samples.size(),
              seconds, mb, dir.c_str());
  const std::string base =
      (std::filesystem::path(dir) / ("nadine-bench-recording-" + std::to_string(getpid()))).string();
  report("mcap", run_mcap(samples, topics, base + ".mcap", false), samples.size(), mb);
  report("mcap-lz4", run_mcap(samples, topics, base + "-lz4.mcap", false, nadine::recording::mcap::Compression::kLz4),
         samples.size(), mb);
  report("mcap-none", run_mcap(samples, topics, base + "-none.mcap", false, nadine::recording::mcap::Compression::kNone),
         samples.size(), mb);
  report("mcap+views", run_mcap(samples, topics, base + "-views.mcap", true), samples.size(), mb);
  report("jsonl", run_jsonl(samples, topics, base + ".jsonl"), samples.size(), mb);
  for (const char* suffix : {".mcap", "-lz4.mcap", "-none.mcap", "-views.mcap", ".jsonl"})
    std::filesystem::remove(base + suffix);
  for (auto& p : samples) {
    dds_sample_free(p.c_sample, p.type->descriptor, DDS_FREE_CONTENTS);
    std::free(p.c_sample);
  }
  return 0;
}
