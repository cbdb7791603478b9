#pragma once
// The rig: the channels an animation frame carries (names, normalised ranges, neutral values) and
// the per-robot tuning the animation layers read (action-unit gains, emotion prototypes, viseme
// poses, gaze geometry). Read from configs/robots/<robot>.yaml, section `rig:`.
#include <nadine/common/config.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "nadine/animation/viseme.h"

namespace nadine::animation {

struct ChannelSpec {
  std::string name;
  float min = -1.0f;
  float max = 1.0f;
  float neutral = 0.0f;
  std::string group;         // neck, eyes, lids, face, mouth, body (free text, for masks and docs)
  float range_deg = 0.0f;    // degrees at |value| = 1, for channels gaze drives (0: not angular)
  float max_velocity = 0.0f; // normalised units per second the layers aim to respect (0: no limit)

  float clamp(float v) const;
};

// One action unit of an emotion prototype, with its weight and the intensity it needs to show.
struct EmotionActionUnit {
  std::string au;
  float weight = 1.0f;
  float min_intensity = 0.0f;
};

// A sparse channel pose: (channel index, value).
using ChannelDeltas = std::vector<std::pair<int, float>>;

class Rig {
 public:
  std::string name;
  double lip_lead_ms = 40.0;
  std::vector<ChannelSpec> channels;
  std::map<std::string, ChannelDeltas> action_units;                   // AU -> channel gains
  std::map<std::string, std::vector<EmotionActionUnit>> emotions;      // label -> AUs
  std::array<ChannelDeltas, kVisemeCount> viseme_poses;                // absolute mouth values

  // Index of a channel, -1 when the rig has no such channel.
  int index_of(const std::string& channel) const;
  std::size_t size() const { return channels.size(); }
  std::vector<float> neutral_pose() const;
  std::vector<std::string> channel_names() const;
};

// Reads the `rig:` section (channels required, everything else optional). Throws ConfigError.
Rig read_rig(ConfigNode node);
// Loads a rig file (the YAML root must hold `rig:`). Throws ConfigError.
Rig load_rig_file(const std::filesystem::path& file);

}  // namespace nadine::animation
