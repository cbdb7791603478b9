#include "nadine/affect/simulation.h"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace nadine::affect {

SimulationScript read_simulation_script(ConfigNode root) {
  SimulationScript script;
  std::string scale_text = "ocean";
  root.get_choice("personality_scale", scale_text, {"ocean", "unit", "likert5"});
  const PersonalityScale scale = *parse_personality_scale(scale_text);
  if (!root.has("personality")) root.fail("personality", "is required");
  script.personality = read_personality(root.child("personality"), scale, Personality{0, 0, 0, 0, 0});

  ConfigNode settings = root.child("settings");
  read_model_settings(settings, script.settings);
  settings.finish();
  // The top-level tick_ms is the tick; settings.tick_ms may repeat it but not contradict it.
  if (root.has("tick_ms")) {
    std::int64_t tick_ms = 0;
    root.get("tick_ms", tick_ms, 1, 60'000);
    if (settings.has("tick_ms") && tick_ms != script.settings.tick_ms) {
      root.fail("tick_ms", std::to_string(tick_ms) + " contradicts settings.tick_ms (" +
                               std::to_string(script.settings.tick_ms) + ")");
    }
    script.settings.tick_ms = tick_ms;
    check_model_settings(root, script.settings);
  } else {
    root.skip("tick_ms");
  }
  root.require("until_ms", script.until_ms);
  if (script.until_ms < 0 || script.until_ms > 86'400'000) root.fail("until_ms", "must lie in [0, 86400000]");

  for (ConfigNode event : root.items("events")) {
    ScriptEvent item;
    event.require("t_ms", item.t_ms);
    if (item.t_ms < 0 || item.t_ms > script.until_ms) {
      event.fail("t_ms", std::to_string(item.t_ms) + " is outside [0, until_ms]");
    }
    std::string label;
    event.require("emotion", label);
    const std::optional<EmotionLabel> parsed = parse_emotion_label(label);
    if (!parsed) {
      event.fail(
          "emotion",
          "'" + label + "' is not one of: happiness, sadness, anger, fear, disgust, surprise, neutral");
    }
    item.label = *parsed;
    event.require("intensity", item.intensity);
    if (!(item.intensity >= 0.0 && item.intensity <= 1.0)) {
      event.fail("intensity", std::to_string(item.intensity) + " is out of range [0, 1]");
    }
    event.get("cause", item.cause);
    event.finish();
    script.events.push_back(std::move(item));
  }
  std::stable_sort(script.events.begin(), script.events.end(),
                   [](const ScriptEvent& a, const ScriptEvent& b) { return a.t_ms < b.t_ms; });
  root.finish();
  return script;
}

Result<SimulationScript> load_simulation_script(const std::filesystem::path& file) {
  try {
    return read_simulation_script(ConfigNode::load_file(file, /*apply_env=*/false));
  } catch (const ConfigError& e) {
    return make_error(ErrorCode::kInvalidArgument, e.what());
  }
}

std::vector<SimulationRecord> run_simulation(const SimulationScript& script) {
  AffectEngine engine(script.settings, script.personality);
  std::vector<SimulationRecord> records;
  auto tick_until = [&](std::int64_t t_ms) {
    while (engine.next_tick_ms() <= t_ms) {
      engine.run_next_tick();
      SimulationRecord record;
      record.kind = SimulationRecord::Kind::kTick;
      record.snapshot = engine.snapshot();
      records.push_back(std::move(record));
    }
  };
  for (std::size_t i = 0; i < script.events.size(); ++i) {
    const ScriptEvent& event = script.events[i];
    tick_until(event.t_ms);
    const Result<double> stored = engine.on_emotion(event.t_ms, event.label, event.intensity, event.cause);
    SimulationRecord record;
    record.kind = SimulationRecord::Kind::kEvent;
    record.event_index = static_cast<int>(i);
    record.stored_intensity = stored.value_or(0.0);  // the script reader already rejected bad input
    record.snapshot = engine.snapshot();
    records.push_back(std::move(record));
  }
  tick_until(script.until_ms);
  return records;
}

std::string to_json_line(const SimulationRecord& record) {
  const AffectSnapshot& s = record.snapshot;
  nlohmann::ordered_json line;
  line["t_ms"] = s.t_ms;
  line["kind"] = record.kind == SimulationRecord::Kind::kEvent ? "event" : "tick";
  line["emotion"]["label"] = to_string(s.emotion);
  line["emotion"]["intensity"] = s.emotion_intensity;
  line["emotion"]["pad"] = {s.emotion_pad[0], s.emotion_pad[1], s.emotion_pad[2]};
  line["mood"]["pad"] = {s.mood[0], s.mood[1], s.mood[2]};
  line["mood"]["octant"] = s.mood_octant;
  line["mood"]["strength"] = s.mood_strength;
  line["default_mood"] = {s.default_mood[0], s.default_mood[1], s.default_mood[2]};
  return line.dump();
}

}  // namespace nadine::affect
