#include "nadine/dds/topics.h"

#include <algorithm>
#include <set>

namespace nadine::dds::topics {

using R = Reliability;
using D = Durability;

// clang-format off
const TopicSpec kVideoFrame    {"sensor/video_frame",        "nadine::VideoFrame",     {R::kBestEffort, 1,    D::kVolatile,       0,  100}, "camera_id", "15-30 Hz"};
const TopicSpec kAudioChunk    {"sensor/audio_chunk",        "nadine::AudioChunk",     {R::kReliable,   50,   D::kVolatile},                "mic_id",    "50 Hz"};
const TopicSpec kFaces         {"perception/faces",          "nadine::FaceArray",      {R::kReliable,   10,   D::kVolatile},                "camera_id", "<= 10 Hz"};
const TopicSpec kUserState     {"perception/user_state",     "nadine::UserState",      {R::kReliable,   1,    D::kTransientLocal},          "user_id",   "on change"};
const TopicSpec kVoiceActivity {"perception/voice_activity", "nadine::VoiceActivity",  {R::kReliable,   10,   D::kVolatile},                "mic_id",    "events"};
const TopicSpec kUtterance     {"perception/utterance",      "nadine::Utterance",      {R::kReliable,   100,  D::kVolatile},                "",          "partials + finals"};
const TopicSpec kRobotResponse {"dialogue/robot_response",   "nadine::RobotResponse",  {R::kReliable,   32,   D::kVolatile},                "",          "events"};
const TopicSpec kDialogueTurn  {"dialogue/turn",             "nadine::DialogueTurn",   {R::kReliable,   1000, D::kTransientLocal},          "",          "events"};
const TopicSpec kAgentStatus   {"dialogue/agent_status",     "nadine::AgentStatus",    {R::kReliable,   1,    D::kTransientLocal},          "",          "on change"};
const TopicSpec kMemoryEvent   {"memory/event",              "nadine::MemoryEvent",    {R::kReliable,   32,   D::kVolatile},                "",          "events"};
const TopicSpec kAffectState   {"affect/state",              "nadine::AffectState",    {R::kReliable,   1,    D::kTransientLocal, 2000},    "",          "on change + 2 Hz"};
const TopicSpec kRobotSpeech   {"speech/robot_speech",       "nadine::RobotSpeech",    {R::kReliable,   32,   D::kVolatile},                "",          "events"};
const TopicSpec kAudioOut      {"speech/audio_out",          "nadine::AudioChunk",     {R::kReliable,   50,   D::kVolatile},                "mic_id",    "50 Hz while speaking"};
const TopicSpec kAnimationFrame{"control/animation_frame",   "nadine::AnimationFrame", {R::kBestEffort, 1,    D::kVolatile,       60, 50, Liveliness::kAutomatic, 200}, "", "50-100 Hz"};
const TopicSpec kActuatorState {"control/actuator_state",    "nadine::ActuatorState",  {R::kBestEffort, 1,    D::kVolatile},                "",          "10-50 Hz"};
const TopicSpec kEmergencyStop {"control/estop",             "nadine::EmergencyStop",  {R::kReliable,   1,    D::kTransientLocal},          "",          "on change"};
const TopicSpec kSimActuatorState{"sim/actuator_state",      "nadine::ActuatorState",  {R::kBestEffort, 1,    D::kVolatile},                "",          "10-50 Hz"};
const TopicSpec kHeartbeat     {"system/heartbeat",          "nadine::Heartbeat",      {R::kReliable,   1,    D::kTransientLocal, 1000, 0, Liveliness::kManualByTopic, 1000}, "service", "2 Hz"};
// clang-format on

}  // namespace nadine::dds::topics

namespace nadine::dds {

const std::vector<const TopicSpec*>& all_topics() {
  static const std::vector<const TopicSpec*> table = {
      &topics::kVideoFrame,    &topics::kAudioChunk,   &topics::kFaces,         &topics::kUserState,
      &topics::kVoiceActivity, &topics::kUtterance,    &topics::kRobotResponse, &topics::kDialogueTurn,
      &topics::kAgentStatus,   &topics::kMemoryEvent,  &topics::kAffectState,   &topics::kRobotSpeech,
      &topics::kAudioOut,      &topics::kAnimationFrame, &topics::kActuatorState, &topics::kEmergencyStop,
      &topics::kHeartbeat,     &topics::kSimActuatorState,
  };
  return table;
}

// Derived from the adapters' real publishers and subscribers (services/*/src/*_adapter.cpp, the
// CLI's commands, the demo); topic_access_test checks the sources against this table. The spy
// (kReadsEverything) reads every row without being listed.
const std::vector<TopicAccess>& topic_access() {
  // Every service created by run_service publishes its heartbeat.
  static const std::vector<std::string_view> services = {
      "sensor-gateway",  "vision",       "asr-bridge", "agent",      "memory-store", "affect-engine",
      "animation-engine", "actuator-bridge", "llm-gateway", "tool-hub", "dashboard",
  };
  // clang-format off
  static const std::vector<TopicAccess> table = {
      {&topics::kVideoFrame,     {"sensor-gateway", "nadine-demo"},
                                 {"vision", "dashboard"}},
      {&topics::kAudioChunk,     {"sensor-gateway", "nadine-demo"},
                                 {"asr-bridge"}},
      {&topics::kFaces,          {"vision"},
                                 {"asr-bridge", "dashboard"}},
      {&topics::kUserState,      {"vision", "nadine-chat", "nadine-demo", "nadine-bench-e2e", "nadine-bench-turn-taking"},
                                 {"agent", "asr-bridge", "affect-engine", "animation-engine", "dashboard", "nadine-demo"}},
      {&topics::kVoiceActivity,  {"asr-bridge"},
                                 {"agent", "vision"}},
      {&topics::kUtterance,      {"asr-bridge", "nadine-chat", "nadine-say", "nadine-demo", "nadine-bench-e2e", "nadine-bench-turn-taking"},
                                 {"agent", "animation-engine", "dashboard", "nadine-demo"}},
      {&topics::kRobotResponse,  {"agent"},
                                 {"affect-engine", "animation-engine", "dashboard", "nadine-chat", "nadine-say", "nadine-demo", "nadine-bench-e2e",
                                  "nadine-bench-turn-taking"}},
      {&topics::kDialogueTurn,   {"agent"},
                                 {"memory-store", "nadine-demo"}},
      {&topics::kAgentStatus,    {"agent"},
                                 {"animation-engine", "dashboard", "nadine-bench-e2e", "nadine-bench-turn-taking"}},
      {&topics::kMemoryEvent,    {"memory-store"},
                                 {"agent", "vision", "dashboard"}},
      {&topics::kAffectState,    {"affect-engine"},
                                 {"agent", "animation-engine", "dashboard", "nadine-chat", "nadine-demo"}},
      {&topics::kRobotSpeech,    {"animation-engine"},
                                 {"agent", "asr-bridge", "dashboard", "nadine-demo"}},
      {&topics::kAudioOut,       {"animation-engine"},
                                 {"asr-bridge", "sensor-gateway", "nadine-demo", "nadine-bench-e2e", "nadine-bench-turn-taking"}},
      {&topics::kAnimationFrame, {"animation-engine"},
                                 {"actuator-bridge", "dashboard"}},
      {&topics::kActuatorState,  {"actuator-bridge"},
                                 {"dashboard"}},
      // The operator identity is the emergency-stop button (a tool or a panel that holds the key).
      {&topics::kEmergencyStop,  {"operator"},
                                 {"actuator-bridge"}},
      // nadine chat and say read it to know the agent's participant (tools/cli/include/nadine/cli/agent_link.h).
      {&topics::kHeartbeat,      services,
                                 {"dashboard", "nadine-status", "nadine-chat", "nadine-say", "nadine-demo"}},
      {&topics::kSimActuatorState, {"actuator-sim"},
                                 {}},
  };
  // clang-format on
  return table;
}

TopicGrants grants_of(std::string_view identity) {
  TopicGrants grants;
  for (const TopicAccess& row : topic_access()) {
    auto has = [&](const std::vector<std::string_view>& names) {
      return std::find(names.begin(), names.end(), identity) != names.end();
    };
    if (has(row.publishers)) grants.publish.push_back(row.topic->name);
    if (identity == kReadsEverything || has(row.subscribers)) grants.subscribe.push_back(row.topic->name);
  }
  return grants;
}

std::vector<std::string_view> access_identities() {
  std::set<std::string_view> names = {kReadsEverything};
  for (const TopicAccess& row : topic_access()) {
    names.insert(row.publishers.begin(), row.publishers.end());
    names.insert(row.subscribers.begin(), row.subscribers.end());
  }
  return {names.begin(), names.end()};
}

const TopicSpec* find_topic(std::string_view name) {
  for (const TopicSpec* spec : all_topics()) {
    if (spec->name == name) return spec;
  }
  return nullptr;
}

}  // namespace nadine::dds
