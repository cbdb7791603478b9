#include "nadine/dashboard/dashboard_state.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace nadine::dashboard {
namespace {

using json = nlohmann::json;

// Actuator feedback is what the robot really does; animation frames (what it was asked to do)
// draw the face only while no actuator state arrived for this long (no bridge running).
constexpr Nanos kActuatorFreshNs = 500 * kNanosPerMilli;

double round3(double v) {
  if (!std::isfinite(v)) return 0.0;
  return std::round(v * 1000.0) / 1000.0;
}

std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

template <class T>
void trim_front(std::deque<T>& ring, std::size_t max) {
  while (ring.size() > max) ring.pop_front();
}

}  // namespace

struct DashboardState::Impl {
  Nanos start = 0;

  std::map<std::string, double> face;
  std::string face_source;
  Nanos last_actuator = std::numeric_limits<Nanos>::min() / 2;
  Nanos last_face_event = std::numeric_limits<Nanos>::min() / 2;
  bool face_dirty = false;
  std::string bridge_state;
  std::vector<std::string> faults;

  std::deque<json> chat;
  json partial = nullptr;
  json speech = {{"speaking", false}};
  json agent = {{"state", "unknown"}};

  json mood = nullptr;
  std::deque<json> mood_history;
  Nanos last_mood_sample = std::numeric_limits<Nanos>::min() / 2;

  struct User {
    json info;
    Nanos last_seen = 0;
  };
  std::map<std::string, User> users;
  std::map<std::uint32_t, json> faces;  // camera id -> faces

  struct Service {
    json info;
    Nanos last = 0;
  };
  std::map<std::string, Service> services;

  struct Rate {
    std::deque<Nanos> arrivals;
    std::uint64_t total = 0;
  };
  std::map<std::string, Rate> rates;
  Nanos last_health = std::numeric_limits<Nanos>::min() / 2;

  std::deque<DashboardEvent> events;
  std::uint64_t next_seq = 1;
};

DashboardState::DashboardState(DashboardConfig config, const Clock& clock)
    : config_(std::move(config)), clock_(clock), impl_(std::make_shared<Impl>()) {
  impl_->start = clock_.now();
}

namespace {

double ms_since(Nanos start, Nanos t) { return std::round(to_millis(t - start)); }

json face_json(const DashboardState::Impl& s) {
  json channels = json::object();
  for (const auto& [name, value] : s.face) channels[name] = round3(value);
  return json{{"source", s.face_source}, {"channels", channels}, {"bridge_state", s.bridge_state},
              {"faults", s.faults}};
}

json users_json(const DashboardState::Impl& s, Nanos start) {
  json out = json::array();
  for (const auto& [id, user] : s.users) {
    json u = user.info;
    u["last_seen_ms"] = ms_since(start, user.last_seen);
    out.push_back(std::move(u));
  }
  return out;
}

json faces_json(const DashboardState::Impl& s) {
  json out = json::array();
  for (const auto& [camera, faces] : s.faces) {
    for (const json& f : faces) out.push_back(f);
  }
  return out;
}

void prune_rate(DashboardState::Impl::Rate& rate, Nanos now, Nanos window) {
  while (!rate.arrivals.empty() && rate.arrivals.front() <= now - window) rate.arrivals.pop_front();
}

json health_json(DashboardState::Impl& s, const DashboardConfig& config, Nanos now) {
  json services = json::array();
  for (const auto& [name, service] : s.services) {
    json entry = service.info;
    const double age_ms = to_millis(now - service.last);
    entry["age_ms"] = std::round(age_ms);
    const std::string state = entry.value("state", "");
    entry["alive"] = age_ms <= config.heartbeat_timeout_ms && state != "finalized";
    services.push_back(std::move(entry));
  }
  const Nanos window = millis(config.rate_window_ms);
  json topics = json::array();
  for (auto& [topic, rate] : s.rates) {
    prune_rate(rate, now, window);
    double hz = 0;
    const std::size_t n = rate.arrivals.size();
    if (n > 0 && n < static_cast<std::size_t>(config.max_rate_samples)) {
      hz = static_cast<double>(n) / to_seconds(window);
    } else if (n >= 2) {
      // The ring is full: the window holds more than it keeps, measure over what it keeps.
      const Nanos span = rate.arrivals.back() - rate.arrivals.front();
      hz = span > 0 ? static_cast<double>(n - 1) / to_seconds(span) : 0.0;
    }
    topics.push_back({{"topic", topic}, {"rate_hz", round3(hz)}, {"total", rate.total}});
  }
  return json{{"services", services}, {"topics", topics}};
}

json* find_chat(std::deque<json>& chat, const std::string& id) {
  for (auto it = chat.rbegin(); it != chat.rend(); ++it) {
    if ((*it)["id"] == id) return &*it;
  }
  return nullptr;
}

std::string user_name(const DashboardState::Impl& s, const std::string& user_id) {
  auto it = s.users.find(user_id);
  if (it == s.users.end()) return "";
  return it->second.info.value("name", "");
}

}  // namespace

namespace {

// Appends one event to the ring; the caller holds the state's mutex and notifies afterwards.
void emit(DashboardState::Impl& s, const DashboardConfig& config, const char* type, const json& data) {
  s.events.push_back(DashboardEvent{s.next_seq++, type, dump(data)});
  trim_front(s.events, static_cast<std::size_t>(config.max_events));
}

}  // namespace

void DashboardState::on_actuator_state(const ChannelValues& joints, const std::string& bridge_state,
                                       const std::vector<std::string>& faults) {
  const Nanos now = clock_.now();
  {
    std::lock_guard lock(mutex_);
    Impl& s = *impl_;
    for (const auto& [name, value] : joints) s.face[name] = value;
    s.face_source = "actuator";
    s.last_actuator = now;
    s.bridge_state = bridge_state;
    s.faults = faults;
    s.face_dirty = true;
    if (now - s.last_face_event < millis(config_.face_event_ms)) return;
    s.last_face_event = now;
    s.face_dirty = false;
    emit(*impl_, config_, "face", face_json(s));
  }
  changed_.notify_all();
}

void DashboardState::on_animation_frame(const ChannelValues& channels) {
  const Nanos now = clock_.now();
  {
    std::lock_guard lock(mutex_);
    Impl& s = *impl_;
    if (now - s.last_actuator < kActuatorFreshNs) return;
    for (const auto& [name, value] : channels) s.face[name] = value;
    s.face_source = "animation";
    s.face_dirty = true;
    if (now - s.last_face_event < millis(config_.face_event_ms)) return;
    s.last_face_event = now;
    s.face_dirty = false;
    emit(*impl_, config_, "face", face_json(s));
  }
  changed_.notify_all();
}

void DashboardState::on_response(const ResponseEvent& r) {
  const Nanos now = clock_.now();
  {
    std::lock_guard lock(mutex_);
    Impl& s = *impl_;
    const std::string id = "r:" + r.response_id;
    json* line = find_chat(s.chat, id);
    if (line == nullptr) {
      s.chat.push_back(json{{"id", id},
                            {"kind", "robot"},
                            {"response_id", r.response_id},
                            {"utterance_id", r.utterance_id},
                            {"user_id", r.user_id},
                            {"text", ""},
                            {"segments", 0},
                            {"complete", false},
                            {"tool_calls", json::array()},
                            {"retrieved", nullptr},
                            {"t_ms", ms_since(s.start, now)}});
      trim_front(s.chat, static_cast<std::size_t>(config_.max_chat_lines));
      line = &s.chat.back();
    }
    json& l = *line;
    if (!r.text.empty()) {
      std::string text = l["text"].get<std::string>();
      if (!text.empty()) text += ' ';
      l["text"] = text + r.text;
    }
    l["segments"] = l["segments"].get<int>() + 1;
    for (const ToolCallEvent& t : r.tool_calls) {
      l["tool_calls"].push_back({{"name", t.name},
                                 {"arguments_json", t.arguments_json},
                                 {"error", t.error},
                                 {"elapsed_ms", round3(t.elapsed_ms)}});
    }
    if (!r.retrieved_json.empty()) {
      if (static_cast<int>(r.retrieved_json.size()) > config_.max_retrieved_chars) {
        l["retrieved"] = r.retrieved_json.substr(0, static_cast<std::size_t>(config_.max_retrieved_chars)) + "…";
      } else {
        json parsed = json::parse(r.retrieved_json, nullptr, /*allow_exceptions=*/false);
        l["retrieved"] = parsed.is_discarded() ? json(r.retrieved_json) : parsed;
      }
    }
    if (!r.category.empty()) l["category"] = r.category;
    if (!r.gesture.empty()) l["gesture"] = r.gesture;
    if (r.is_last_segment) {
      l["complete"] = true;
      l["emotion"] = r.emotion;
      l["intensity"] = round3(r.intensity);
      l["timings"] = {{"contextualise_ms", round3(r.contextualise_ms)}, {"retrieve_ms", round3(r.retrieve_ms)},
                      {"first_token_ms", round3(r.first_token_ms)},     {"tools_ms", round3(r.tools_ms)},
                      {"total_ms", round3(r.total_ms)}};
    }
    emit(*impl_, config_, "chat", l);
  }
  changed_.notify_all();
}

void DashboardState::on_utterance(const UtteranceEvent& u) {
  const Nanos now = clock_.now();
  {
    std::lock_guard lock(mutex_);
    Impl& s = *impl_;
    if (!u.is_final) {
      s.partial = {{"user_id", u.user_id}, {"text", u.text}};
      emit(*impl_, config_, "partial", s.partial);
    } else {
      s.partial = nullptr;
      const std::string id = "u:" + (u.utterance_id.empty() ? std::to_string(impl_->next_seq) : u.utterance_id);
      json* line = find_chat(s.chat, id);
      if (line == nullptr) {
        s.chat.push_back(json{{"id", id}, {"kind", "user"}, {"t_ms", ms_since(s.start, now)}});
        trim_front(s.chat, static_cast<std::size_t>(config_.max_chat_lines));
        line = &s.chat.back();
      }
      json& l = *line;
      l["utterance_id"] = u.utterance_id;
      l["user_id"] = u.user_id;
      l["name"] = user_name(s, u.user_id);
      l["text"] = u.text;
      l["confidence"] = round3(u.confidence);
      emit(*impl_, config_, "partial", nullptr);
      emit(*impl_, config_, "chat", l);
    }
  }
  changed_.notify_all();
}

void DashboardState::on_affect(const AffectEvent& a) {
  const Nanos now = clock_.now();
  {
    std::lock_guard lock(mutex_);
    Impl& s = *impl_;
    s.mood = {{"p", round3(a.p)},         {"a", round3(a.a)},
              {"d", round3(a.d)},         {"octant", a.octant},
              {"strength", a.strength},   {"emotion", a.emotion},
              {"intensity", round3(a.emotion_intensity)}};
    json data = {{"current", s.mood}};
    if (now - s.last_mood_sample >= millis(config_.mood_sample_ms)) {
      s.last_mood_sample = now;
      json point = {{"t_ms", ms_since(s.start, now)}, {"p", round3(a.p)}, {"a", round3(a.a)}, {"d", round3(a.d)}};
      s.mood_history.push_back(point);
      trim_front(s.mood_history, static_cast<std::size_t>(config_.max_mood_points));
      data["point"] = point;
    }
    emit(*impl_, config_, "mood", data);
  }
  changed_.notify_all();
}

void DashboardState::on_user(const UserEvent& u) {
  if (u.user_id.empty()) return;
  const Nanos now = clock_.now();
  {
    std::lock_guard lock(mutex_);
    Impl& s = *impl_;
    Impl::User& user = s.users[u.user_id];
    user.last_seen = now;
    user.info = {{"user_id", u.user_id},
                 {"present", u.present},
                 {"is_new", u.is_new},
                 {"name", u.name},
                 {"emotion", u.emotion},
                 {"emotion_confidence", round3(u.emotion_confidence)},
                 {"bearing_deg", round3(u.bearing_deg)},
                 {"elevation_deg", round3(u.elevation_deg)},
                 {"distance_m", round3(u.distance_m)},
                 {"is_active_user", u.is_active_user}};
    // Bounded: drop the absent person seen longest ago, else the one seen longest ago.
    while (static_cast<int>(s.users.size()) > config_.max_users) {
      auto victim = s.users.end();
      for (auto it = s.users.begin(); it != s.users.end(); ++it) {
        if (it->first == u.user_id) continue;
        const bool absent = !it->second.info.value("present", false);
        if (victim == s.users.end()) {
          victim = it;
          continue;
        }
        const bool victim_absent = !victim->second.info.value("present", false);
        if ((absent && !victim_absent) ||
            (absent == victim_absent && it->second.last_seen < victim->second.last_seen)) {
          victim = it;
        }
      }
      if (victim == s.users.end()) break;
      s.users.erase(victim);
    }
    emit(*impl_, config_, "users", users_json(s, s.start));
  }
  changed_.notify_all();
}

void DashboardState::on_faces(std::uint32_t camera_id, const std::vector<FaceEvent>& faces) {
  {
    std::lock_guard lock(mutex_);
    Impl& s = *impl_;
    json list = json::array();
    for (const FaceEvent& f : faces) {
      list.push_back({{"camera_id", camera_id},
                      {"track_id", f.track_id},
                      {"user_id", f.user_id},
                      {"name", f.name},
                      {"identity_confidence", round3(f.identity_confidence)},
                      {"bearing_deg", round3(f.bearing_deg)},
                      {"elevation_deg", round3(f.elevation_deg)},
                      {"distance_m", round3(f.distance_m)},
                      {"bbox", {round3(f.x), round3(f.y), round3(f.width), round3(f.height)}},
                      {"expression", f.expression},
                      {"expression_confidence", round3(f.expression_confidence)}});
    }
    const bool changed = s.faces[camera_id] != list;
    s.faces[camera_id] = std::move(list);
    if (!changed) return;
    emit(*impl_, config_, "faces", faces_json(s));
  }
  changed_.notify_all();
}

void DashboardState::on_heartbeat(const HeartbeatEvent& h) {
  if (h.service.empty()) return;
  const Nanos now = clock_.now();
  std::lock_guard lock(mutex_);
  Impl::Service& service = impl_->services[h.service];
  service.last = now;
  service.info = {{"service", h.service}, {"pid", h.pid}, {"host", h.host}, {"state", h.state}, {"version", h.version}};
  // No event per beat: the periodic health event carries the ages.
}

void DashboardState::on_speech(const SpeechEvent& sp) {
  {
    std::lock_guard lock(mutex_);
    Impl& s = *impl_;
    const bool speaking = sp.state == "started" || sp.state == "viseme";
    s.speech = {{"speaking", speaking}, {"response_id", sp.response_id}, {"state", sp.state},
                {"viseme", sp.viseme}};
    if (!sp.text.empty()) s.speech["text"] = sp.text;
    emit(*impl_, config_, "speech", s.speech);
  }
  changed_.notify_all();
}

void DashboardState::on_agent_status(const AgentStatusEvent& a) {
  {
    std::lock_guard lock(mutex_);
    impl_->agent = {{"state", a.state}, {"user_id", a.user_id}, {"session_id", a.session_id}};
    emit(*impl_, config_, "agent", impl_->agent);
  }
  changed_.notify_all();
}

void DashboardState::count_message(const std::string& topic) {
  const Nanos now = clock_.now();
  std::lock_guard lock(mutex_);
  Impl::Rate& rate = impl_->rates[topic];
  rate.arrivals.push_back(now);
  ++rate.total;
  prune_rate(rate, now, millis(config_.rate_window_ms));
  trim_front(rate.arrivals, static_cast<std::size_t>(config_.max_rate_samples));
}

bool DashboardState::tick() {
  const Nanos now = clock_.now();
  bool emitted = false;
  {
    std::lock_guard lock(mutex_);
    Impl& s = *impl_;
    if (s.face_dirty && now - s.last_face_event >= millis(config_.face_event_ms)) {
      s.last_face_event = now;
      s.face_dirty = false;
      emit(*impl_, config_, "face", face_json(s));
      emitted = true;
    }
    if (now - s.last_health >= millis(config_.health_period_ms)) {
      s.last_health = now;
      emit(*impl_, config_, "health", health_json(s, config_, now));
      emitted = true;
    }
  }
  if (emitted) changed_.notify_all();
  return emitted;
}

std::string DashboardState::snapshot_json() const {
  const Nanos now = clock_.now();
  std::lock_guard lock(mutex_);
  Impl& s = *impl_;
  json chat = json::array();
  for (const json& line : s.chat) chat.push_back(line);
  json history = json::array();
  for (const json& point : s.mood_history) history.push_back(point);
  json out = {{"seq", s.next_seq - 1},
              {"now_ms", ms_since(s.start, now)},
              {"face", face_json(s)},
              {"speech", s.speech},
              {"agent", s.agent},
              {"chat", chat},
              {"partial", s.partial},
              {"mood", {{"current", s.mood}, {"history", history}}},
              {"users", users_json(s, s.start)},
              {"faces", faces_json(s)},
              {"health", health_json(s, config_, now)}};
  return dump(out);
}

std::uint64_t DashboardState::last_seq() const {
  std::lock_guard lock(mutex_);
  return impl_->next_seq - 1;
}

std::optional<std::vector<DashboardEvent>> DashboardState::events_since(std::uint64_t after) const {
  std::lock_guard lock(mutex_);
  const auto& events = impl_->events;
  std::vector<DashboardEvent> out;
  if (after >= impl_->next_seq - 1) return out;
  if (events.empty() || events.front().seq > after + 1) return std::nullopt;
  for (const DashboardEvent& e : events) {
    if (e.seq > after) out.push_back(e);
  }
  return out;
}

void DashboardState::wait_for_events(std::uint64_t after, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  const std::uint64_t generation = wake_generation_;
  changed_.wait_for(lock, timeout,
                    [&] { return impl_->next_seq - 1 > after || wake_generation_ != generation; });
}

void DashboardState::wake() {
  {
    std::lock_guard lock(mutex_);
    ++wake_generation_;
  }
  changed_.notify_all();
}

}  // namespace nadine::dashboard
