#pragma once
// DashboardState: folds what the mesh says (face channels, dialogue, mood, people, heartbeats,
// topic traffic) into one JSON snapshot for the browser, and into a numbered stream of incremental
// JSON events for Server-Sent Events. No DDS here: the adapter converts the messages into the plain
// structs below. Memory is bounded: every history is a ring buffer sized by DashboardConfig.
//
// Thread safe: DDS listener threads feed it while HTTP threads read snapshots and wait for events.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "nadine/common/clock.h"
#include "nadine/common/config.h"

namespace nadine::dashboard {

struct DashboardConfig {
  std::string listen = "127.0.0.1:8080";  // host:port of the HTTP server; port 0 = any free port
  int max_chat_lines = 200;               // conversation entries kept
  int max_mood_points = 600;              // mood samples kept for the plot
  int mood_sample_ms = 250;               // at most one mood sample per interval
  int max_events = 1000;                  // incremental events kept for SSE clients that lag
  int face_event_ms = 33;                 // face channel events at most this often (~30 Hz)
  int rate_window_ms = 5000;              // sliding window of the topic rates
  int max_rate_samples = 2000;            // arrival stamps kept per topic
  int heartbeat_timeout_ms = 2000;        // a service without a heartbeat for this long is down
  int max_users = 64;                     // people remembered (absent ones are dropped first)
  int health_period_ms = 1000;            // health/rates event period (tick())
  int max_retrieved_chars = 8000;         // retrieved_json longer than this is cut
};

// Reads the `dashboard:` section; throws ConfigError (file:line: key: message).
DashboardConfig read_dashboard_config(ConfigNode node);

// Splits "host:port"; the host must be a loopback address or "localhost".
struct ListenAddress {
  std::string host;
  int port = 0;
};
std::optional<ListenAddress> parse_listen_address(const std::string& listen);

// --- events in, DDS free ---

using ChannelValues = std::vector<std::pair<std::string, double>>;

struct ToolCallEvent {
  std::string name;
  std::string arguments_json;
  std::string error;
  double elapsed_ms = 0;
};

struct ResponseEvent {
  std::string response_id;
  std::string utterance_id;
  std::string user_id;
  std::uint32_t segment_index = 0;
  bool is_last_segment = false;
  std::string text;
  std::string emotion;  // the appraisal, meaningful on the last segment
  double intensity = 0;
  std::string category;
  std::string gesture;
  std::vector<ToolCallEvent> tool_calls;
  double contextualise_ms = 0, retrieve_ms = 0, first_token_ms = 0, tools_ms = 0, total_ms = 0;
  std::string retrieved_json;
};

struct UtteranceEvent {
  std::string utterance_id;
  std::string user_id;
  std::string text;
  double confidence = 0;
  bool is_final = false;
};

struct AffectEvent {
  double p = 0, a = 0, d = 0;
  std::string octant;
  std::string strength;
  std::string emotion;
  double emotion_intensity = 0;
};

struct UserEvent {
  std::string user_id;
  bool present = false;
  bool is_new = false;
  std::string name;
  std::string emotion;
  double emotion_confidence = 0;
  double bearing_deg = 0, elevation_deg = 0, distance_m = 0;
  bool is_active_user = false;
};

struct FaceEvent {
  std::uint32_t track_id = 0;
  std::string user_id;
  std::string name;
  double identity_confidence = 0;
  double bearing_deg = 0, elevation_deg = 0, distance_m = 0;
  double x = 0, y = 0, width = 0, height = 0;  // bounding box, pixels
  std::string expression;
  double expression_confidence = 0;
};

struct HeartbeatEvent {
  std::string service;
  std::uint32_t pid = 0;
  std::string host;
  std::string state;  // lifecycle state name: active, inactive, finalized, ...
  std::string version;
};

struct SpeechEvent {
  std::string response_id;
  std::string state;  // started, viseme, finished, interrupted
  std::string text;
  std::string viseme;
};

struct AgentStatusEvent {
  std::string state;  // idle, listening, thinking, speaking
  std::string user_id;
  std::string session_id;
};

// One incremental update: "id: seq / event: type / data: json" on the SSE stream.
struct DashboardEvent {
  std::uint64_t seq = 0;
  std::string type;  // face, chat, partial, mood, users, faces, speech, agent, health
  std::string json;  // the data object
};

class DashboardState {
 public:
  DashboardState(DashboardConfig config, const Clock& clock);

  // Face channels: source "actuator" (control/actuator_state, measured joint values, normalised)
  // or "animation" (control/animation_frame). Actuator values win while they are fresh.
  void on_actuator_state(const ChannelValues& joints, const std::string& bridge_state,
                         const std::vector<std::string>& faults);
  void on_animation_frame(const ChannelValues& channels);
  void on_response(const ResponseEvent& response);
  void on_utterance(const UtteranceEvent& utterance);
  void on_affect(const AffectEvent& affect);
  void on_user(const UserEvent& user);
  void on_faces(std::uint32_t camera_id, const std::vector<FaceEvent>& faces);
  void on_heartbeat(const HeartbeatEvent& heartbeat);
  void on_speech(const SpeechEvent& speech);
  void on_agent_status(const AgentStatusEvent& status);
  // Counts one message on `topic` for the rates (call it for every sample, kept or not).
  void count_message(const std::string& topic);

  // Emits the periodic health event (service ages, topic rates) when health_period_ms passed.
  // Returns true if it emitted one.
  bool tick();

  // The whole state as one JSON object (see README.md for the shape).
  std::string snapshot_json() const;
  // The newest event's seq (0: none yet).
  std::uint64_t last_seq() const;
  // Events with seq > after, oldest first; nullopt if some of them already left the ring (the
  // client lagged: send it a fresh snapshot instead).
  std::optional<std::vector<DashboardEvent>> events_since(std::uint64_t after) const;
  // Blocks until an event with seq > after exists, wake() was called or `timeout` passed.
  void wait_for_events(std::uint64_t after, std::chrono::milliseconds timeout) const;
  // Wakes every current waiter (shutdown). Not sticky: several servers may share one state, and
  // stopping one must not make the others' waits spin; waiters use a bounded timeout anyway.
  void wake();

  const DashboardConfig& config() const { return config_; }

  struct Impl;  // the JSON-holding state, defined in the .cpp

 private:

  const DashboardConfig config_;
  const Clock& clock_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::uint64_t wake_generation_ = 0;
  std::shared_ptr<Impl> impl_;
};

}  // namespace nadine::dashboard
