// nadine-bench-affect (`nadine bench affect`): the cost of one event and of one tick, in ns.
//   nadine-bench-affect [--rounds N] [--json]
// Each round times a batch of operations on a prepared engine (the preparation is not timed) and
// divides by the batch size; the figures are the median, p10, p90 and minimum over the rounds.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "nadine/affect/affect_engine.h"

using namespace nadine::affect;

namespace {

using Clock = std::chrono::steady_clock;

struct Stats {
  double median, p10, p90, min;
};

Stats stats_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[static_cast<std::size_t>(q * (v.size() - 1))]; };
  return {at(0.5), at(0.1), at(0.9), v.front()};
}

// Keeps the optimiser from dropping work whose result is unused.
volatile double g_sink = 0.0;

struct EventSpec {
  EmotionLabel label;
  double intensity;
};

std::vector<EventSpec> event_mix(int count) {
  std::mt19937 rng(1234);
  std::uniform_int_distribution<int> label(0, kEmotionCount - 1);
  std::uniform_real_distribution<double> intensity(0.1, 1.0);
  std::vector<EventSpec> out;
  for (int i = 0; i < count; ++i) out.push_back({label_at(label(rng)), intensity(rng)});
  return out;
}

// An engine in mid-conversation: a few active emotions and a displaced mood.
EngineState busy_state(const ModelSettings& settings, const Personality& personality) {
  AffectEngine engine(settings, personality);
  const std::vector<EventSpec> warmup = event_mix(12);
  for (int i = 0; i < 12; ++i)
    (void)engine.on_emotion(1500 * i, warmup[i].label, warmup[i].intensity, "user-1");
  return engine.save_state();
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 301;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--rounds") == 0 && i + 1 < argc) {
      rounds = std::max(5, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--json") == 0) {
      json = true;
    } else {
      std::fprintf(stderr, "usage: nadine-bench-affect [--rounds N] [--json]\n");
      return 2;
    }
  }
  const ModelSettings settings;  // the defaults: alma_congruent, geometric, linear
  const Personality personality{0.4, 0.3, 0.6, 0.5, -0.2};
  const EngineState busy = busy_state(settings, personality);
  constexpr int kBatch = 64;
  const std::vector<EventSpec> events = event_mix(kBatch);

  // Events: kBatch appraisals at one time stamp (no tick runs inside), each on a busy engine.
  std::vector<double> event_ns;
  AffectEngine engine(settings, personality);
  for (int r = 0; r < rounds; ++r) {
    (void)engine.restore_state(busy);
    const std::int64_t now = engine.now_ms();
    const auto start = Clock::now();
    for (const EventSpec& e : events)
      g_sink = g_sink + *engine.on_emotion(now, e.label, e.intensity, "user-1");
    const auto stop = Clock::now();
    event_ns.push_back(std::chrono::duration<double, std::nano>(stop - start).count() / kBatch);
  }

  // Ticks in the emotion phase: kTickBatch ticks on the busy engine (pull/push, decay, removal).
  // The batch is short enough that emotions stay active throughout (checked below).
  constexpr int kTickBatch = 16;
  std::vector<double> tick_ns;
  std::size_t active_after = 0;
  for (int r = 0; r < rounds; ++r) {
    (void)engine.restore_state(busy);
    const auto start = Clock::now();
    for (int i = 0; i < kTickBatch; ++i) engine.run_next_tick();
    const auto stop = Clock::now();
    g_sink = g_sink + engine.mood()[0];
    active_after = engine.snapshot().active.size();
    tick_ns.push_back(std::chrono::duration<double, std::nano>(stop - start).count() / kTickBatch);
  }
  if (active_after == 0) std::fprintf(stderr, "warning: the emotion-phase batch ran out of emotions\n");

  // Ticks in the return phase: no emotions, the mood returning to the default.
  std::vector<double> return_ns;
  EngineState returning = busy;
  returning.entries.clear();
  returning.mood = {-0.9, 0.9, -0.9};
  for (int r = 0; r < rounds; ++r) {
    (void)engine.restore_state(returning);
    const auto start = Clock::now();
    for (int i = 0; i < kBatch; ++i) engine.run_next_tick();
    const auto stop = Clock::now();
    g_sink = g_sink + engine.mood()[0];
    return_ns.push_back(std::chrono::duration<double, std::nano>(stop - start).count() / kBatch);
  }

  // A snapshot, what the service builds for every publication.
  std::vector<double> snapshot_ns;
  (void)engine.restore_state(busy);
  for (int r = 0; r < rounds; ++r) {
    const auto start = Clock::now();
    for (int i = 0; i < kBatch; ++i) g_sink = g_sink + engine.snapshot().emotion_intensity;
    const auto stop = Clock::now();
    snapshot_ns.push_back(std::chrono::duration<double, std::nano>(stop - start).count() / kBatch);
  }

  const std::pair<const char*, Stats> rows[] = {{"event", stats_of(event_ns)},
                                                {"tick_emotion", stats_of(tick_ns)},
                                                {"tick_return", stats_of(return_ns)},
                                                {"snapshot", stats_of(snapshot_ns)}};
  if (json) {
    std::printf("{\"rounds\":%d,\"batch\":%d", rounds, kBatch);
    for (const auto& [name, s] : rows) {
      std::printf(",\"%s_ns\":{\"median\":%.1f,\"p10\":%.1f,\"p90\":%.1f,\"min\":%.1f}", name, s.median,
                  s.p10, s.p90, s.min);
    }
    std::printf("}\n");
  } else {
    std::printf("affect engine benchmark: %d rounds of %d operations, ns per operation\n", rounds, kBatch);
    std::printf("%-14s %10s %10s %10s %10s\n", "operation", "median", "p10", "p90", "min");
    for (const auto& [name, s] : rows) {
      std::printf("%-14s %10.1f %10.1f %10.1f %10.1f\n", name, s.median, s.p10, s.p90, s.min);
    }
    const double event_median = rows[0].second.median;
    std::printf("(busy engine: %zu entries, %zu active labels after the tick batch)\n", busy.entries.size(),
                active_after);
    std::printf("goal: < 5000 ns per event -> %s\n", event_median < 5000.0 ? "met" : "NOT met");
  }
  return 0;
}
