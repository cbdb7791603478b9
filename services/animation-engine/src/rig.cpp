#include "nadine/animation/rig.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace nadine::animation {

float ChannelSpec::clamp(float v) const {
  if (!std::isfinite(v)) return neutral;
  return std::clamp(v, min, max);
}

int Rig::index_of(const std::string& channel) const {
  for (std::size_t i = 0; i < channels.size(); ++i) {
    if (channels[i].name == channel) return static_cast<int>(i);
  }
  return -1;
}

std::vector<float> Rig::neutral_pose() const {
  std::vector<float> pose;
  pose.reserve(channels.size());
  for (const auto& c : channels) pose.push_back(c.neutral);
  return pose;
}

std::vector<std::string> Rig::channel_names() const {
  std::vector<std::string> names;
  for (const auto& c : channels) names.push_back(c.name);
  return names;
}

namespace {

// A mapping of channel name -> value, every name checked against the rig.
ChannelDeltas read_channel_map(ConfigNode node, const Rig& rig, float lo, float hi) {
  ChannelDeltas out;
  for (const auto& key : node.keys()) {
    const int index = rig.index_of(key);
    if (index < 0) node.fail(key, "is not a channel of the rig");
    float value = 0.0f;
    node.get(key, value, lo, hi);
    out.emplace_back(index, value);
  }
  node.finish();
  return out;
}

}  // namespace

Rig read_rig(ConfigNode node) {
  Rig rig;
  node.get("name", rig.name);
  node.get("lip_lead_ms", rig.lip_lead_ms, 0.0, 200.0);
  if (!node.has("channels")) node.fail("channels", "is required (the list of animation channels)");
  std::set<std::string> seen;
  for (auto item : node.items("channels")) {
    ChannelSpec c;
    item.require("name", c.name);
    if (c.name.empty() || c.name.size() > 31) item.fail("name", "must be 1..31 characters");
    if (!seen.insert(c.name).second) item.fail("name", "'" + c.name + "' is listed twice");
    item.get("min", c.min, -1.0, 1.0);
    item.get("max", c.max, -1.0, 1.0);
    if (!(c.min < c.max)) item.fail("max", "must be greater than min");
    item.get("neutral", c.neutral, c.min, c.max);
    item.get("group", c.group);
    item.get("range_deg", c.range_deg, 0.0, 180.0);
    item.get("max_velocity", c.max_velocity, 0.0, 1000.0);
    item.finish();
    rig.channels.push_back(c);
  }
  if (rig.channels.empty()) node.fail("channels", "must list at least one channel");
  if (rig.channels.size() > 64) node.fail("channels", "at most 64 channels fit an animation frame");

  auto aus = node.child("action_units");
  for (const auto& au : aus.keys()) rig.action_units[au] = read_channel_map(aus.child(au), rig, -2.0f, 2.0f);
  aus.finish();

  auto emotions = node.child("emotions");
  for (const auto& label : emotions.keys()) {
    std::vector<EmotionActionUnit> list;
    for (auto item : emotions.items(label)) {
      EmotionActionUnit e;
      item.require("au", e.au);
      if (!rig.action_units.count(e.au)) item.fail("au", "'" + e.au + "' is not defined under action_units");
      item.get("weight", e.weight, 0.0, 2.0);
      item.get("min_intensity", e.min_intensity, 0.0, 1.0);
      item.finish();
      list.push_back(e);
    }
    rig.emotions[label] = list;
  }
  emotions.finish();

  auto visemes = node.child("visemes");
  for (const auto& name : visemes.keys()) {
    const auto v = viseme_from_name(name);
    if (!v) visemes.fail(name, "is not a viseme (sil PP FF TH DD kk CH SS nn RR aa E ih oh ou)");
    rig.viseme_poses[static_cast<int>(*v)] = read_channel_map(visemes.child(name), rig, -1.0f, 1.0f);
  }
  visemes.finish();
  node.finish();
  return rig;
}

Rig load_rig_file(const std::filesystem::path& file) {
  auto root = ConfigNode::load_file(file, false);
  Rig rig = read_rig(root.child("rig"));
  root.finish();
  return rig;
}

}  // namespace nadine::animation
