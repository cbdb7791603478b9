#pragma once
// The affect simulator behind `nadine affect simulate SCRIPT.yaml`: a script gives the personality,
// model settings, a tick period, an end time and timed events; the run yields one record after
// each event and after each tick, in time order.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "nadine/affect/affect_config.h"
#include "nadine/affect/affect_engine.h"
#include "nadine/common/config.h"
#include "nadine/common/result.h"

namespace nadine::affect {

struct ScriptEvent {
  std::int64_t t_ms = 0;
  EmotionLabel label = EmotionLabel::kNeutral;
  double intensity = 0.0;
  std::string cause;
};

struct SimulationScript {
  Personality personality;
  ModelSettings settings;
  std::int64_t until_ms = 0;
  std::vector<ScriptEvent> events;  // stably sorted by t_ms (equal stamps keep script order)
};

// Reads a script from its root node; throws nadine::ConfigError naming the key. Keys:
//   personality: {O, C, E, A, N}   personality_scale: ocean|unit|likert5 (default ocean)
//   settings: {any key of the spec's §11}   tick_ms (default 500)   until_ms (required)
//   events: [{t_ms, emotion, intensity, cause}]
SimulationScript read_simulation_script(ConfigNode root);
Result<SimulationScript> load_simulation_script(const std::filesystem::path& file);

struct SimulationRecord {
  enum class Kind { kEvent, kTick };
  Kind kind = Kind::kTick;
  AffectSnapshot snapshot;
  int event_index = -1;           // into SimulationScript::events, for kEvent
  double stored_intensity = 0.0;  // what on_emotion returned, for kEvent
};

// Runs the script on a fresh engine: every tick up to until_ms inclusive and every event, in time
// order (a tick at the same time as an event runs first, as AffectEngine::on_emotion advances).
std::vector<SimulationRecord> run_simulation(const SimulationScript& script);

// The JSON-lines format, numbers in shortest round-trip (full double) precision:
// {"t_ms":1000,"kind":"event","emotion":{"label":..,"intensity":..,"pad":[..]},
//  "mood":{"pad":[..],"octant":..,"strength":..},"default_mood":[..]}
std::string to_json_line(const SimulationRecord& record);

}  // namespace nadine::affect
