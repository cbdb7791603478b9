#pragma once
// Shared helpers for the animation tests: the real rig and gesture files, a manual tick loop.
#include <catch2/catch.hpp>

#include <memory>
#include <string>
#include <vector>

#include "nadine/animation/animation_engine.h"

namespace nadine::animation::testing {

inline std::string source_path(const std::string& relative) { return std::string(NADINE_SOURCE_DIR) + "/" + relative; }

inline const Rig& nadine_rig() {
  static const Rig rig = load_rig_file(source_path("configs/robots/nadine.yaml"));
  return rig;
}

inline std::unique_ptr<AnimationEngine> make_engine(AnimationConfig config = {}) {
  auto engine = AnimationEngine::create_from_files(config, NADINE_SOURCE_DIR);
  if (!engine) FAIL(engine.error().describe());
  return std::move(engine).value();
}

inline int channel(const std::string& name) {
  const int i = nadine_rig().index_of(name);
  REQUIRE(i >= 0);
  return i;
}

struct Recording {
  std::vector<Frame> frames;
  std::vector<AudioChunk> audio;
  std::vector<SpeechEvent> events;
  std::vector<BodyEvent> body;
};

// Ticks the engine at its period from `start` for `duration`, appending everything it produced.
inline Nanos run(AnimationEngine& engine, Nanos start, Nanos duration, Recording& rec) {
  const Nanos period = engine.tick_period();
  Nanos t = start;
  for (; t < start + duration; t += period) {
    TickResult r = engine.tick(t);
    rec.frames.push_back(r.frame);
    for (auto& a : r.audio) rec.audio.push_back(std::move(a));
    for (auto& e : r.events) rec.events.push_back(std::move(e));
    for (auto& b : r.body) rec.body.push_back(std::move(b));
  }
  return t;
}

inline const SpeechEvent* find_event(const Recording& rec, SpeechState state, std::uint32_t segment = 0) {
  for (const auto& e : rec.events) {
    if (e.state == state && e.segment_index == segment) return &e;
  }
  return nullptr;
}

}  // namespace nadine::animation::testing
