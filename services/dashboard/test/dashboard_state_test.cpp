#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <atomic>
#include <thread>

#include "nadine/dashboard/dashboard_state.h"

using nadine::ManualClock;
using nadine::dashboard::DashboardConfig;
using nadine::dashboard::DashboardState;
using json = nlohmann::json;
namespace d = nadine::dashboard;

namespace {

json snapshot(const DashboardState& s) { return json::parse(s.snapshot_json()); }

std::vector<d::DashboardEvent> all_events(const DashboardState& s, std::uint64_t after = 0) {
  auto events = s.events_since(after);
  REQUIRE(events.has_value());
  return *events;
}

std::vector<std::string> types(const std::vector<d::DashboardEvent>& events) {
  std::vector<std::string> out;
  for (const auto& e : events) out.push_back(e.type);
  return out;
}

d::ResponseEvent segment(const std::string& id, std::uint32_t index, const std::string& text, bool last) {
  d::ResponseEvent r;
  r.response_id = id;
  r.utterance_id = "utt-1";
  r.user_id = "u-1";
  r.segment_index = index;
  r.text = text;
  r.is_last_segment = last;
  return r;
}

}  // namespace

TEST_CASE("an empty state has a complete snapshot shape", "[dashboard]") {
  ManualClock clock(1000);
  DashboardState state(DashboardConfig{}, clock);
  const json s = snapshot(state);
  for (const char* key : {"seq", "now_ms", "face", "speech", "agent", "chat", "partial", "mood", "users", "faces", "health"}) {
    INFO(key);
    CHECK(s.contains(key));
  }
  CHECK(s["seq"] == 0);
  CHECK(s["chat"].empty());
  CHECK(s["mood"]["history"].empty());
  CHECK(state.last_seq() == 0);
  CHECK(state.events_since(0)->empty());
}

TEST_CASE("face channels come from the actuator state and win over animation frames while fresh", "[dashboard]") {
  ManualClock clock(0);
  DashboardConfig config;
  config.face_event_ms = 0;
  DashboardState state(config, clock);

  state.on_animation_frame({{"jaw_open", 0.3}, {"head_yaw", -0.2}});
  json s = snapshot(state);
  CHECK(s["face"]["source"] == "animation");
  CHECK(s["face"]["channels"]["jaw_open"].get<double>() == Approx(0.3));

  clock.advance_ms(10);
  state.on_actuator_state({{"jaw_open", 0.6}}, "active", {"neck: overheating"});
  clock.advance_ms(10);
  state.on_animation_frame({{"jaw_open", 0.1}});  // ignored: the actuator state is fresh
  s = snapshot(state);
  CHECK(s["face"]["source"] == "actuator");
  CHECK(s["face"]["channels"]["jaw_open"].get<double>() == Approx(0.6));
  CHECK(s["face"]["channels"]["head_yaw"].get<double>() == Approx(-0.2));  // kept from before
  CHECK(s["face"]["bridge_state"] == "active");
  CHECK(s["face"]["faults"] == json::array({"neck: overheating"}));

  clock.advance_ms(1000);  // the bridge went quiet: animation frames draw the face again
  state.on_animation_frame({{"jaw_open", 0.1}});
  s = snapshot(state);
  CHECK(s["face"]["source"] == "animation");
  CHECK(s["face"]["channels"]["jaw_open"].get<double>() == Approx(0.1));
  CHECK(types(all_events(state)) == std::vector<std::string>{"face", "face", "face"});
}

TEST_CASE("face events are throttled and the last frame is flushed by tick()", "[dashboard]") {
  ManualClock clock(0);
  DashboardConfig config;
  config.face_event_ms = 33;
  config.health_period_ms = 1000000;
  DashboardState state(config, clock);
  state.tick();  // the first health event
  const std::uint64_t start = state.last_seq();

  state.on_animation_frame({{"jaw_open", 0.1}});  // emitted
  clock.advance_ms(10);
  state.on_animation_frame({{"jaw_open", 0.2}});  // throttled
  clock.advance_ms(10);
  state.on_animation_frame({{"jaw_open", 0.3}});  // throttled
  auto events = all_events(state, start);
  REQUIRE(events.size() == 1);
  CHECK(json::parse(events[0].json)["channels"]["jaw_open"].get<double>() == Approx(0.1));

  CHECK_FALSE(state.tick());  // 20 ms after the last event: still too early
  clock.advance_ms(13);
  CHECK(state.tick());
  events = all_events(state, start);
  REQUIRE(events.size() == 2);
  CHECK(json::parse(events[1].json)["channels"]["jaw_open"].get<double>() == Approx(0.3));
  CHECK_FALSE(state.tick());  // nothing pending
}

TEST_CASE("response segments fold into one chat line with tools, timings and retrieved memories", "[dashboard]") {
  ManualClock clock(0);
  DashboardState state(DashboardConfig{}, clock);
  state.on_user(d::UserEvent{"u-1", true, false, "Alice", "happiness", 0.8, 10, 0, 1.2, true});
  state.on_utterance(d::UtteranceEvent{"utt-1", "u-1", "what is the", 0.5, false});
  CHECK(snapshot(state)["partial"]["text"] == "what is the");
  state.on_utterance(d::UtteranceEvent{"utt-1", "u-1", "what is the weather", 0.9, true});

  d::ResponseEvent first = segment("resp-1", 0, "Let me check.", false);
  first.tool_calls.push_back(d::ToolCallEvent{"weather", R"({"city":"Singapore"})", "unreachable", 12.5});
  first.retrieved_json = R"({"memories":[{"text":"Alice likes rain"}],"knowledge":[]})";
  state.on_response(first);
  d::ResponseEvent last = segment("resp-1", 1, "I cannot reach the weather service.", true);
  last.emotion = "sadness";
  last.intensity = 0.4;
  last.category = "request";
  last.total_ms = 321;
  state.on_response(last);

  const json s = snapshot(state);
  CHECK(s["partial"].is_null());
  REQUIRE(s["chat"].size() == 2);
  const json& user = s["chat"][0];
  CHECK(user["kind"] == "user");
  CHECK(user["name"] == "Alice");
  CHECK(user["text"] == "what is the weather");
  const json& robot = s["chat"][1];
  CHECK(robot["kind"] == "robot");
  CHECK(robot["text"] == "Let me check. I cannot reach the weather service.");
  CHECK(robot["segments"] == 2);
  CHECK(robot["complete"] == true);
  CHECK(robot["emotion"] == "sadness");
  CHECK(robot["category"] == "request");
  CHECK(robot["timings"]["total_ms"].get<double>() == Approx(321));
  REQUIRE(robot["tool_calls"].size() == 1);
  CHECK(robot["tool_calls"][0]["name"] == "weather");
  CHECK(robot["tool_calls"][0]["error"] == "unreachable");
  CHECK(robot["retrieved"]["memories"][0]["text"] == "Alice likes rain");  // parsed, not a string

  const auto events = all_events(state);
  CHECK(types(events) ==
        std::vector<std::string>{"users", "partial", "partial", "chat", "chat", "chat"});
  // The second robot chat event carries the whole line so far: the page replaces the element.
  CHECK(json::parse(events.back().json)["segments"] == 2);
}

TEST_CASE("malformed or huge retrieved_json is kept as text, never thrown", "[dashboard]") {
  ManualClock clock(0);
  DashboardConfig config;
  config.max_retrieved_chars = 20;
  DashboardState state(config, clock);
  d::ResponseEvent r = segment("r", 0, "hi", true);
  r.retrieved_json = "{not json";
  state.on_response(r);
  CHECK(snapshot(state)["chat"][0]["retrieved"] == "{not json");
  r = segment("r2", 0, "hi", true);
  r.retrieved_json = std::string(100, 'x');
  state.on_response(r);
  const std::string cut = snapshot(state)["chat"][1]["retrieved"];
  CHECK(cut.rfind(std::string(20, 'x'), 0) == 0);
  CHECK(cut.size() < 30);
  // Invalid UTF-8 in a text does not break the JSON either.
  state.on_utterance(d::UtteranceEvent{"x", "u-1", "bad \xff\xfe bytes", 1, true});
  CHECK_NOTHROW(snapshot(state));
}

TEST_CASE("the chat and the mood history are bounded rings", "[dashboard]") {
  ManualClock clock(0);
  DashboardConfig config;
  config.max_chat_lines = 3;
  config.max_mood_points = 4;
  config.mood_sample_ms = 100;
  config.max_events = 16;
  DashboardState state(config, clock);
  for (int i = 0; i < 10; ++i) {
    state.on_utterance(d::UtteranceEvent{"utt-" + std::to_string(i), "u-1", "line " + std::to_string(i), 1, true});
  }
  json s = snapshot(state);
  REQUIRE(s["chat"].size() == 3);
  CHECK(s["chat"][0]["text"] == "line 7");
  CHECK(s["chat"][2]["text"] == "line 9");

  for (int i = 0; i < 10; ++i) {
    state.on_affect(d::AffectEvent{0.1 * i, -0.1 * i, 0.05, "Exuberant", "slightly", "happiness", 0.5});
    clock.advance_ms(100);
  }
  s = snapshot(state);
  REQUIRE(s["mood"]["history"].size() == 4);
  CHECK(s["mood"]["history"][3]["p"].get<double>() == Approx(0.9));
  CHECK(s["mood"]["history"][0]["t_ms"] == 600);
  CHECK(s["mood"]["current"]["octant"] == "Exuberant");

  // The event ring is bounded too; a client that lagged past it gets nullopt (-> a new snapshot).
  CHECK_FALSE(state.events_since(0).has_value());
  CHECK(state.events_since(state.last_seq() - 5)->size() == 5);
}

TEST_CASE("mood samples are thinned to mood_sample_ms but the current mood always updates", "[dashboard]") {
  ManualClock clock(0);
  DashboardConfig config;
  config.mood_sample_ms = 500;
  DashboardState state(config, clock);
  state.on_affect(d::AffectEvent{0.1, 0, 0, "Relaxed", "slightly", "neutral", 0});
  clock.advance_ms(200);
  state.on_affect(d::AffectEvent{0.2, 0, 0, "Relaxed", "slightly", "neutral", 0});
  clock.advance_ms(300);
  state.on_affect(d::AffectEvent{0.3, 0, 0, "Relaxed", "slightly", "neutral", 0});
  const json s = snapshot(state);
  CHECK(s["mood"]["history"].size() == 2);
  CHECK(s["mood"]["current"]["p"].get<double>() == Approx(0.3));
  const auto events = all_events(state);
  REQUIRE(events.size() == 3);
  CHECK(json::parse(events[0].json).contains("point"));
  CHECK_FALSE(json::parse(events[1].json).contains("point"));
  CHECK(json::parse(events[2].json).contains("point"));
}

TEST_CASE("people are keyed by user id and bounded, absent ones dropped first", "[dashboard]") {
  ManualClock clock(0);
  DashboardConfig config;
  config.max_users = 2;
  DashboardState state(config, clock);
  state.on_user(d::UserEvent{"u-1", true, true, "Alice", "neutral", 0.5, 12, 1, 1.0, true});
  clock.advance_ms(1);
  state.on_user(d::UserEvent{"u-2", false, false, "Bob", "", 0, 0, 0, 0, false});
  clock.advance_ms(1);
  state.on_user(d::UserEvent{"u-1", true, false, "Alice", "happiness", 0.9, -20, 0, 1.5, true});
  clock.advance_ms(1);
  state.on_user(d::UserEvent{"u-3", true, true, "", "surprise", 0.7, 30, 0, 2.0, false});
  const json users = snapshot(state)["users"];
  REQUIRE(users.size() == 2);
  CHECK(users[0]["user_id"] == "u-1");
  CHECK(users[0]["emotion"] == "happiness");
  CHECK(users[0]["bearing_deg"].get<double>() == Approx(-20));
  CHECK(users[1]["user_id"] == "u-3");  // absent Bob was dropped, present Alice kept
  state.on_user(d::UserEvent{});         // no id: ignored
  CHECK(snapshot(state)["users"].size() == 2);
}

TEST_CASE("heartbeats give each service an age and an alive flag", "[dashboard]") {
  ManualClock clock(0);
  DashboardConfig config;
  config.heartbeat_timeout_ms = 2000;
  DashboardState state(config, clock);
  state.on_heartbeat(d::HeartbeatEvent{"agent", 41, "host", "active", "0.1"});
  state.on_heartbeat(d::HeartbeatEvent{"vision", 42, "host", "active", "0.1"});
  clock.advance_ms(1500);
  state.on_heartbeat(d::HeartbeatEvent{"agent", 41, "host", "active", "0.1"});
  clock.advance_ms(1000);
  state.on_heartbeat(d::HeartbeatEvent{"tts", 43, "host", "finalized", "0.1"});
  const json services = snapshot(state)["health"]["services"];
  REQUIRE(services.size() == 3);
  CHECK(services[0]["service"] == "agent");
  CHECK(services[0]["alive"] == true);
  CHECK(services[0]["age_ms"] == 1000);
  CHECK(services[1]["service"] == "tts");
  CHECK(services[1]["alive"] == false);  // finalized: stopped on purpose
  CHECK(services[2]["service"] == "vision");
  CHECK(services[2]["alive"] == false);  // 2500 ms without a beat
  CHECK(services[2]["age_ms"] == 2500);
}

TEST_CASE("topic rates are counted over a sliding window on the injected clock", "[dashboard]") {
  ManualClock clock(0);
  DashboardConfig config;
  config.rate_window_ms = 1000;
  config.health_period_ms = 1000;
  DashboardState state(config, clock);
  for (int i = 0; i < 50; ++i) {  // 50 Hz for one second
    state.count_message("control/animation_frame");
    clock.advance_ms(20);
  }
  state.count_message("affect/state");
  auto rate_of = [&](const std::string& topic) {
    const json s = snapshot(state);  // kept alive: the loop below refers into it
    for (const json& t : s["health"]["topics"]) {
      if (t["topic"] == topic) return t;
    }
    FAIL("no topic " << topic);
    return json();
  };
  CHECK(rate_of("control/animation_frame")["rate_hz"].get<double>() == Approx(49.0));  // the one at t=0 left
  CHECK(rate_of("control/animation_frame")["total"] == 50);
  CHECK(rate_of("affect/state")["rate_hz"].get<double>() == Approx(1.0));
  clock.advance_ms(2000);
  CHECK(rate_of("control/animation_frame")["rate_hz"].get<double>() == Approx(0.0));
  CHECK(rate_of("control/animation_frame")["total"] == 50);

  CHECK(state.tick());  // health event with the same content
  const auto events = all_events(state);
  REQUIRE(events.back().type == "health");
  CHECK(json::parse(events.back().json)["topics"].size() == 2);
  CHECK_FALSE(state.tick());
  clock.advance_ms(1000);
  CHECK(state.tick());
}

TEST_CASE("a full rate ring measures over the stamps it keeps", "[dashboard]") {
  ManualClock clock(0);
  DashboardConfig config;
  config.rate_window_ms = 10000;
  config.max_rate_samples = 11;
  DashboardState state(config, clock);
  for (int i = 0; i < 100; ++i) {  // 100 Hz, far more than 11 stamps in the window
    state.count_message("t");
    clock.advance_ms(10);
  }
  const json t = snapshot(state)["health"]["topics"][0];
  CHECK(t["rate_hz"].get<double>() == Approx(100.0));
}

TEST_CASE("speech, agent status and faces are events and part of the snapshot", "[dashboard]") {
  ManualClock clock(0);
  DashboardState state(DashboardConfig{}, clock);
  state.on_speech(d::SpeechEvent{"resp-1", "started", "Hello", ""});
  CHECK(snapshot(state)["speech"]["speaking"] == true);
  state.on_speech(d::SpeechEvent{"resp-1", "viseme", "", "AA"});
  CHECK(snapshot(state)["speech"]["viseme"] == "AA");
  state.on_speech(d::SpeechEvent{"resp-1", "finished", "", ""});
  CHECK(snapshot(state)["speech"]["speaking"] == false);
  state.on_agent_status(d::AgentStatusEvent{"thinking", "u-1", "s-1"});
  CHECK(snapshot(state)["agent"]["state"] == "thinking");

  d::FaceEvent f;
  f.track_id = 7;
  f.user_id = "u-1";
  f.name = "Alice";
  f.expression = "happiness";
  f.width = 80;
  state.on_faces(0, {f});
  state.on_faces(0, {f});  // unchanged: no second event
  const json faces = snapshot(state)["faces"];
  REQUIRE(faces.size() == 1);
  CHECK(faces[0]["track_id"] == 7);
  CHECK(faces[0]["bbox"][2].get<double>() == Approx(80));
  CHECK(types(all_events(state)) == std::vector<std::string>{"speech", "speech", "speech", "agent", "faces"});
  state.on_faces(0, {});
  CHECK(snapshot(state)["faces"].empty());
}

TEST_CASE("wait_for_events returns at once when events are newer, and wake() frees waiters", "[dashboard]") {
  ManualClock clock(0);
  DashboardState state(DashboardConfig{}, clock);
  state.on_agent_status(d::AgentStatusEvent{"idle", "", ""});
  state.wait_for_events(0, std::chrono::hours(1));  // returns: seq 1 > 0
  // wake() only frees current waiters, so keep waking until the wait has returned.
  std::atomic<bool> returned{false};
  std::thread waker([&] {
    while (!returned) {
      state.wake();
      std::this_thread::yield();
    }
  });
  state.wait_for_events(state.last_seq(), std::chrono::hours(1));
  returned = true;
  waker.join();
  SUCCEED("no hang");
}
