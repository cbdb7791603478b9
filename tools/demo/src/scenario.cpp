#include "scenario.h"
#include "nadine/text/case.h"
#include "nadine/common/user_id.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <map>

namespace nadine::demo {


namespace {

std::vector<std::string> strings(const YAML::Node& node) {
  std::vector<std::string> out;
  if (!node) return out;
  if (node.IsScalar()) return {node.as<std::string>()};
  for (const auto& item : node) out.push_back(item.as<std::string>());
  return out;
}

}  // namespace

std::string check_expectation(const Expectation& e, const std::string& text, const std::vector<std::string>& tools_used,
                              bool responded, const std::string& retrieved_json) {
  if ((e.response || !e.contains.empty() || !e.contains_any.empty() || !e.tools.empty()) && !responded) {
    return "no reply from the robot";
  }
  const std::string t = nadine::text::ascii_lower(text);
  for (const auto& word : e.contains) {
    if (t.find(nadine::text::ascii_lower(word)) == std::string::npos) return "reply does not mention \"" + word + "\"";
  }
  if (!e.contains_any.empty() &&
      std::none_of(e.contains_any.begin(), e.contains_any.end(), [&](const std::string& w) { return t.find(nadine::text::ascii_lower(w)) != std::string::npos; })) {
    std::string all;
    for (const auto& w : e.contains_any) all += (all.empty() ? "\"" : ", \"") + w + "\"";
    return "reply mentions none of " + all;
  }
  for (const auto& word : e.not_contains) {
    if (t.find(nadine::text::ascii_lower(word)) != std::string::npos) return "reply mentions \"" + word + "\" (it must not)";
  }
  for (const auto& tool : e.tools) {
    if (std::find(tools_used.begin(), tools_used.end(), tool) == tools_used.end()) return "tool " + tool + " was not used";
  }
  const std::string r = nadine::text::ascii_lower(retrieved_json);
  for (const auto& passage : e.retrieved) {
    if (r.find(nadine::text::ascii_lower(passage)) == std::string::npos) return "nothing retrieved mentions \"" + passage + "\"";
  }
  return "";
}

Result<Scenario> load_scenario(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kIo, path + ": " + e.what());
  }
  Scenario s;
  try {
    if (root["title"]) s.title = root["title"].as<std::string>();
    if (root["timeout_s"]) s.timeout_s = root["timeout_s"].as<double>();
    if (s.timeout_s <= 0 || s.timeout_s > 600) return make_error(ErrorCode::kInvalidArgument, path + ": timeout_s must be in (0, 600]");
    if (!root["steps"] || !root["steps"].IsSequence()) return make_error(ErrorCode::kMalformed, path + ": no steps: list");
    std::map<std::string, std::string> person_of;
    if (const YAML::Node people = root["people"]) {
      for (const auto& entry : people) {
        const std::string label = entry.first.as<std::string>();
        const YAML::Node p = entry.second;
        Person person;
        person.name = p["name"] ? p["name"].as<std::string>() : label;
        if (const YAML::Node face = p["face"]) {
          person.face_image = face["image"] ? face["image"].as<std::string>() : "";
          if (face["crop"]) person.face_crop = face["crop"].as<std::vector<int>>();
          if (face["scale"]) person.face_scale = face["scale"].as<double>();
          if (person.face_image.empty()) return make_error(ErrorCode::kMalformed, path + ": people." + label + ".face needs an image");
          if (!person.face_crop.empty() && person.face_crop.size() != 4) {
            return make_error(ErrorCode::kInvalidArgument, path + ": people." + label + ".face.crop is [x, y, width, height]");
          }
          if (person.face_scale <= 0 || person.face_scale > 4) {
            return make_error(ErrorCode::kInvalidArgument, path + ": people." + label + ".face.scale must be in (0, 4]");
          }
        }
        if (p["voice"]) person.voice = p["voice"].as<std::string>();
        person_of[label] = person.name;
        s.people[label] = std::move(person);
      }
    }
    int index = 0;
    std::string last_user;
    for (const auto& node : root["steps"]) {
      ++index;
      const std::string where = path + ": step " + std::to_string(index) + ": ";
      Step step;
      int kinds = 0;
      for (const auto& [key, kind] : {std::pair{"arrive", StepKind::kArrive}, std::pair{"say", StepKind::kSay},
                                      std::pair{"leave", StepKind::kLeave}, std::pair{"check_memory", StepKind::kCheckMemory}}) {
        if (node[key]) {
          step.kind = kind;
          ++kinds;
          if (kind == StepKind::kSay || kind == StepKind::kCheckMemory) step.text = node[key].as<std::string>();
          else step.user = node[key].as<std::string>();
        }
      }
      if (kinds != 1) return make_error(ErrorCode::kMalformed, where + "needs exactly one of arrive, say, leave, check_memory");
      if (node["user"]) step.user = node["user"].as<std::string>();
      if (step.user.empty()) step.user = last_user;  // a say/check follows whoever arrived last
      if (step.user.empty()) return make_error(ErrorCode::kMalformed, where + "no user");
      last_user = step.user;
      if (!fits_user_id(step.user)) {
        return make_error(ErrorCode::kInvalidArgument,
                          where + "user ids are at most " + std::to_string(kMaxUserIdBytes) + " bytes");
      }
      if (node["person"]) person_of[step.user] = node["person"].as<std::string>();
      step.person = person_of.count(step.user) ? person_of[step.user] : step.user;
      if (node["absent"]) step.absent = node["absent"].as<bool>();
      if (node["note"]) step.note = node["note"].as<std::string>();
      if (node["over_robot_after_s"]) {
        if (step.kind != StepKind::kSay) return make_error(ErrorCode::kMalformed, where + "over_robot_after_s belongs to a say step");
        step.over_robot_after_s = node["over_robot_after_s"].as<double>();
        if (step.over_robot_after_s < 0 || step.over_robot_after_s > 30)
          return make_error(ErrorCode::kInvalidArgument, where + "over_robot_after_s must be within 0..30 s");
      }
      if (const YAML::Node e = node["expect"]) {
        step.expect.contains = strings(e["contains"]);
        step.expect.contains_any = strings(e["contains_any"]);
        step.expect.not_contains = strings(e["not_contains"]);
        step.expect.tools = strings(e["tools"]);
        step.expect.retrieved = strings(e["retrieved"]);
        if (e["response"]) step.expect.response = e["response"].as<bool>();
      }
      s.steps.push_back(std::move(step));
    }
  } catch (const YAML::Exception& e) {
    return make_error(ErrorCode::kMalformed, path + ": " + e.what());
  }
  return s;
}

}  // namespace nadine::demo
