#include "dashboard_adapter.h"

#include "nadine/common/lifecycle.h"
#include "nadine/dds/topics.h"

namespace nadine::dashboard {

DashboardAdapter::~DashboardAdapter() {
  // Subscribers go first: their callbacks use the state.
  subscribers_.clear();
}

template <class T, class F>
Status DashboardAdapter::subscribe(const std::shared_ptr<dds::Participant>& participant, const dds::TopicSpec& topic,
                                   F on_sample) {
  DashboardState* state = &state_;
  const std::string name(topic.name);
  auto sub = dds::Subscriber<T>::create(participant, topic, [state, name, on_sample](const T& sample) {
    state->count_message(name);
    on_sample(*state, sample);
  });
  if (!sub) return sub.error();
  subscribers_.push_back(std::shared_ptr<dds::Subscriber<T>>(std::move(sub).value()));
  return {};
}

ResponseEvent DashboardAdapter::to_event(const nadine::RobotResponse& r) {
  ResponseEvent e;
  e.response_id = r.response_id();
  e.utterance_id = r.utterance_id();
  e.user_id = r.user_id().to_string();
  e.segment_index = r.segment_index();
  e.is_last_segment = r.is_last_segment();
  e.text = r.text();
  e.emotion = r.appraisal().emotion().to_string();
  e.intensity = r.appraisal().intensity();
  e.category = r.category().to_string();
  e.gesture = r.gesture().to_string();
  for (const nadine::ToolUse& t : r.tool_calls()) {
    e.tool_calls.push_back(ToolCallEvent{t.name(), t.arguments_json(), t.error(), t.elapsed_ms()});
  }
  const nadine::StageTimings& timings = r.timings();
  e.contextualise_ms = timings.contextualise_ms();
  e.retrieve_ms = timings.retrieve_ms();
  e.first_token_ms = timings.first_token_ms();
  e.tools_ms = timings.tools_ms();
  e.total_ms = timings.total_ms();
  e.retrieved_json = r.retrieved_json();
  return e;
}

UserEvent DashboardAdapter::to_event(const nadine::UserState& u) {
  UserEvent e;
  e.user_id = u.user_id().to_string();
  e.present = u.present();
  e.is_new = u.is_new();
  e.name = u.name();
  e.emotion = u.emotion().to_string();
  e.emotion_confidence = u.emotion_confidence();
  e.bearing_deg = u.location().bearing_deg();
  e.elevation_deg = u.location().elevation_deg();
  e.distance_m = u.location().distance_m();
  e.is_active_user = u.is_active_user();
  return e;
}

AffectEvent DashboardAdapter::to_event(const nadine::AffectState& a) {
  AffectEvent e;
  e.p = a.mood().pad().p();
  e.a = a.mood().pad().a();
  e.d = a.mood().pad().d();
  e.octant = a.mood().octant().to_string();
  e.strength = a.mood().strength().to_string();
  e.emotion = a.emotion().label().to_string();
  e.emotion_intensity = a.emotion().intensity();
  return e;
}

HeartbeatEvent DashboardAdapter::to_event(const nadine::Heartbeat& h) {
  HeartbeatEvent e;
  e.service = h.service().to_string();
  e.pid = h.pid();
  e.host = h.host().to_string();
  e.state = nadine::to_string(static_cast<LifecycleState>(h.state()));
  e.version = h.version().to_string();
  return e;
}

Result<std::unique_ptr<DashboardAdapter>> DashboardAdapter::create(std::shared_ptr<dds::Participant> participant,
                                                                   DashboardState& state, FaceCrops* crops) {
  std::unique_ptr<DashboardAdapter> self(new DashboardAdapter(state));
  namespace t = dds::topics;
  if (crops) {
    // The camera's frames, kept (not decoded) until vision says whose face is where on them.
    Status frames = self->subscribe<nadine::VideoFrame>(participant, t::kVideoFrame, [crops](DashboardState&, const nadine::VideoFrame& m) {
      crops->on_frame(m.camera_id(), m.seq(), m.encoding().to_string(), static_cast<int>(m.width()), static_cast<int>(m.height()), m.data());
    });
    if (!frames) return frames.error();
    Status forgets = self->subscribe<nadine::MemoryEvent>(participant, t::kMemoryEvent, [crops](DashboardState&, const nadine::MemoryEvent& m) {
      if (m.kind() == "forget") crops->forget(m.user_id().to_string());
    });
    if (!forgets) return forgets.error();
  }
  Status ok = self->subscribe<nadine::ActuatorState>(
      participant, t::kActuatorState, [](DashboardState& s, const nadine::ActuatorState& m) {
        ChannelValues joints;
        joints.reserve(m.joints().size());
        for (const nadine::JointState& j : m.joints()) joints.emplace_back(j.name().to_string(), j.measured());
        s.on_actuator_state(joints, m.state().to_string(), m.faults());
      });
  if (!ok) return ok.error();
  ok = self->subscribe<nadine::AnimationFrame>(
      participant, t::kAnimationFrame, [](DashboardState& s, const nadine::AnimationFrame& m) {
        ChannelValues channels;
        channels.reserve(m.channels().size());
        for (const nadine::Channel& c : m.channels()) channels.emplace_back(c.name().to_string(), c.value());
        s.on_animation_frame(channels);
      });
  if (!ok) return ok.error();
  ok = self->subscribe<nadine::RobotResponse>(
      participant, t::kRobotResponse,
      [](DashboardState& s, const nadine::RobotResponse& m) { s.on_response(to_event(m)); });
  if (!ok) return ok.error();
  ok = self->subscribe<nadine::Utterance>(participant, t::kUtterance, [](DashboardState& s, const nadine::Utterance& m) {
    s.on_utterance(UtteranceEvent{m.utterance_id(), m.user_id().to_string(), m.text(), m.confidence(), m.is_final()});
  });
  if (!ok) return ok.error();
  ok = self->subscribe<nadine::AffectState>(
      participant, t::kAffectState, [](DashboardState& s, const nadine::AffectState& m) { s.on_affect(to_event(m)); });
  if (!ok) return ok.error();
  ok = self->subscribe<nadine::UserState>(
      participant, t::kUserState, [](DashboardState& s, const nadine::UserState& m) { s.on_user(to_event(m)); });
  if (!ok) return ok.error();
  ok = self->subscribe<nadine::FaceArray>(participant, t::kFaces, [crops](DashboardState& s, const nadine::FaceArray& m) {
    std::vector<FaceEvent> faces;
    std::vector<FaceBox> boxes;
    for (const nadine::Face& f : m.faces()) {
      FaceEvent e;
      e.track_id = f.track_id();
      e.user_id = f.user_id().to_string();
      e.name = f.name();
      e.identity_confidence = f.identity_confidence();
      e.bearing_deg = f.bearing_deg();
      e.elevation_deg = f.elevation_deg();
      e.distance_m = f.distance_m();
      e.x = f.bbox().x();
      e.y = f.bbox().y();
      e.width = f.bbox().width();
      e.height = f.bbox().height();
      e.expression = f.expression().label().to_string();
      e.expression_confidence = f.expression().confidence();
      boxes.push_back({e.user_id, e.x, e.y, e.width, e.height});
      faces.push_back(std::move(e));
    }
    s.on_faces(m.camera_id(), faces);
    if (crops) crops->on_faces(m.camera_id(), m.seq(), boxes);
  });
  if (!ok) return ok.error();
  ok = self->subscribe<nadine::Heartbeat>(
      participant, t::kHeartbeat, [](DashboardState& s, const nadine::Heartbeat& m) { s.on_heartbeat(to_event(m)); });
  if (!ok) return ok.error();
  ok = self->subscribe<nadine::RobotSpeech>(
      participant, t::kRobotSpeech, [](DashboardState& s, const nadine::RobotSpeech& m) {
        s.on_speech(SpeechEvent{m.response_id(), m.state().to_string(), m.text(), m.viseme().to_string()});
      });
  if (!ok) return ok.error();
  ok = self->subscribe<nadine::AgentStatus>(
      participant, t::kAgentStatus, [](DashboardState& s, const nadine::AgentStatus& m) {
        s.on_agent_status(AgentStatusEvent{m.state().to_string(), m.user_id().to_string(), m.session_id()});
      });
  if (!ok) return ok.error();
  return self;
}

}  // namespace nadine::dashboard
