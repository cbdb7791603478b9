#include "nadine/affect/engine_state_io.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>

namespace nadine::affect {
namespace {

using nlohmann::json;

json pad_json(const Pad& v) {
  return json::array({v[0], v[1], v[2]});
}

Pad pad_from(const json& j) {
  if (!j.is_array() || j.size() != 3)
    throw std::invalid_argument("a PAD point must be an array of 3 numbers");
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

EmotionLabel label_from(const json& j) {
  const std::optional<EmotionLabel> label = parse_emotion_label(j.get<std::string>());
  if (!label) throw std::invalid_argument("unknown emotion label " + j.dump());
  return *label;
}

constexpr int kFormatVersion = 1;

}  // namespace

std::string serialize_state(const EngineState& s, const std::string& settings_hash) {
  json out;
  out["format"] = "nadine-affect-state";
  out["version"] = kFormatVersion;
  out["settings_hash"] = settings_hash;
  out["now_ms"] = s.now_ms;
  out["next_tick_ms"] = s.next_tick_ms;
  out["personality"] = {s.personality.o, s.personality.c, s.personality.e, s.personality.a, s.personality.n};
  out["mood"] = pad_json(s.mood);
  out["default_mood"] = pad_json(s.default_mood);
  json entries = json::array();
  for (const EmotionEntry& e : s.entries) {
    entries.push_back({{"label", to_string(e.label)},
                       {"initial", e.initial},
                       {"baseline", e.baseline},
                       {"intensity", e.intensity},
                       {"x_end", e.x_end},
                       {"calls", e.calls},
                       {"cause", e.cause}});
  }
  out["entries"] = entries;
  const LastAppraisal& last = s.last_appraisal;
  out["last_appraisal"] = {{"present", last.present},
                           {"t_ms", last.t_ms},
                           {"label", to_string(last.label)},
                           {"raw_intensity", last.raw_intensity},
                           {"stored_intensity", last.stored_intensity},
                           {"cause", last.cause}};
  return out.dump(1);
}

Result<EngineState> parse_state(const std::string& text, const std::string& expected_settings_hash) {
  try {
    const json in = json::parse(text);
    if (in.value("format", "") != "nadine-affect-state" || in.value("version", 0) != kFormatVersion) {
      return make_error(ErrorCode::kMalformed, "not a version 1 nadine-affect-state document");
    }
    const std::string hash = in.at("settings_hash").get<std::string>();
    if (hash != expected_settings_hash) {
      return make_error(ErrorCode::kRejected, "the state was written under other model settings (hash " +
                                                  hash + ", now " + expected_settings_hash + ")");
    }
    EngineState s;
    s.now_ms = in.at("now_ms").get<std::int64_t>();
    s.next_tick_ms = in.at("next_tick_ms").get<std::int64_t>();
    const json& p = in.at("personality");
    if (!p.is_array() || p.size() != 5) throw std::invalid_argument("personality must be 5 numbers");
    s.personality = {p[0].get<double>(), p[1].get<double>(), p[2].get<double>(), p[3].get<double>(),
                     p[4].get<double>()};
    s.mood = pad_from(in.at("mood"));
    s.default_mood = pad_from(in.at("default_mood"));
    for (const json& e : in.at("entries")) {
      EmotionEntry entry;
      entry.label = label_from(e.at("label"));
      entry.initial = e.at("initial").get<double>();
      entry.baseline = e.at("baseline").get<double>();
      entry.intensity = e.at("intensity").get<double>();
      entry.x_end = e.at("x_end").get<int>();
      entry.calls = e.at("calls").get<int>();
      entry.cause = e.at("cause").get<std::string>();
      s.entries.push_back(std::move(entry));
    }
    const json& last = in.at("last_appraisal");
    s.last_appraisal.present = last.at("present").get<bool>();
    s.last_appraisal.t_ms = last.at("t_ms").get<std::int64_t>();
    s.last_appraisal.label = label_from(last.at("label"));
    s.last_appraisal.raw_intensity = last.at("raw_intensity").get<double>();
    s.last_appraisal.stored_intensity = last.at("stored_intensity").get<double>();
    s.last_appraisal.cause = last.at("cause").get<std::string>();
    return s;
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kMalformed, std::string("affect state: ") + e.what());
  }
}

Status save_state_file(const std::filesystem::path& file, const EngineState& state,
                       const std::string& settings_hash) {
  const std::filesystem::path temporary = file.string() + ".tmp";
  {
    std::ofstream out(temporary, std::ios::trunc);
    if (!out) return make_error(ErrorCode::kIo, "cannot write " + temporary.string());
    out << serialize_state(state, settings_hash) << '\n';
    if (!out.flush()) return make_error(ErrorCode::kIo, "cannot write " + temporary.string());
  }
  std::error_code error;
  std::filesystem::rename(temporary, file, error);
  if (error)
    return make_error(ErrorCode::kIo, "cannot rename " + temporary.string() + ": " + error.message());
  return {};
}

Result<EngineState> load_state_file(const std::filesystem::path& file,
                                    const std::string& expected_settings_hash) {
  std::ifstream in(file);
  if (!in) return make_error(ErrorCode::kNotFound, "no state file " + file.string());
  std::stringstream text;
  text << in.rdbuf();
  return parse_state(text.str(), expected_settings_hash);
}

}  // namespace nadine::affect
