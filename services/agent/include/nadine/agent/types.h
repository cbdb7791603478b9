#pragma once
// Plain data the agent works on: what comes in from perception and affect, what goes out as
// responses, turns and status. The DDS adapter converts these to and from the IDL types.
#include <cstdint>
#include <string>
#include <vector>

#include "nadine/common/clock.h"

namespace nadine::agent {

struct UtteranceIn {
  std::string utterance_id;
  std::string user_id;
  std::string text;
  double confidence = 1.0;
  bool is_final = true;
};

struct UserInfo {
  std::string user_id;
  std::string name;        // "" while unknown
  bool present = false;
  bool is_new = false;     // enrolled just now
  std::string emotion = "neutral";
  double emotion_confidence = 0;
  bool is_active_user = false;
};

struct AffectInfo {
  std::string emotion = "neutral";
  double intensity = 0;
  std::string mood_octant;   // "Relaxed"
  std::string mood_strength; // "slightly"
  bool known = false;        // false until affect/state arrived
};

struct Passage {
  std::string id;
  std::string text;
  std::string source;        // document name, or session id
  double score = 0;
  Nanos start_unix_ns = 0;
  Nanos end_unix_ns = 0;
};

struct ToolUse {
  std::string name;
  std::string arguments_json;
  std::string error;
  double elapsed_ms = 0;
};

struct Timings {
  double contextualise_ms = 0;
  double retrieve_ms = 0;
  double first_token_ms = 0;
  double tools_ms = 0;
  double total_ms = 0;
};

struct ResponseSegment {
  std::string response_id;
  std::string utterance_id;
  std::string user_id;
  std::uint32_t segment_index = 0;
  bool is_last_segment = false;
  std::string text;
  // On the last segment:
  std::string emotion = "neutral";
  double intensity = 0;
  std::string cause_user_id;
  std::string category = "other";
  std::string gesture = "none";
  std::vector<ToolUse> tool_calls;
  Timings timings;
  std::string retrieved_json;  // knowledge and memories used, for the dashboard
};

struct TurnOut {
  std::string turn_id;
  std::string user_id;
  std::string session_id;
  std::string role;  // user | assistant | event
  std::string text;
  Nanos stamp_unix_ns = 0;
  bool session_end = false;
};

enum class AgentState { kIdle, kListening, kThinking, kSpeaking };
const char* to_string(AgentState state);

}  // namespace nadine::agent
