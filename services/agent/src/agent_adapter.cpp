#include "agent_adapter.h"

#include "nadine/common/log.h"
#include "nadine/text/utf8.h"

namespace nadine::agent {

namespace ndds = nadine::dds;

Result<std::unique_ptr<AgentAdapter>> AgentAdapter::create(std::shared_ptr<ndds::Participant> participant,
                                                           const AgentConfig& config, LlmPort& llm, ToolsPort& tools,
                                                           MemoryPort& memory, const std::string& data_dir) {
  std::unique_ptr<AgentAdapter> self(new AgentAdapter());
  auto responses = ndds::Publisher<nadine::RobotResponse>::create(participant, ndds::topics::kRobotResponse);
  if (!responses) return responses.error();
  self->responses_ = std::move(*responses);
  auto turns = ndds::Publisher<nadine::DialogueTurn>::create(participant, ndds::topics::kDialogueTurn);
  if (!turns) return turns.error();
  self->turns_ = std::move(*turns);
  auto status = ndds::Publisher<nadine::AgentStatus>::create(participant, ndds::topics::kAgentStatus);
  if (!status) return status.error();
  self->status_ = std::move(*status);
  AgentAdapter* raw = self.get();
  self->turn_writer_ = std::make_unique<TurnWriter>(
      config, data_dir, [raw](const TurnOut& t) { raw->publish_turn(t); }, wall_clock_now());
  self->manager_ = std::make_unique<DialogueManager>(config, llm, tools, memory, *raw, SystemClock::instance(), data_dir);
  self->worker_ = std::thread([raw] { raw->run(); });
  if (Status subscribed = self->subscribe(participant); !subscribed) return subscribed.error();
  self->on_status(AgentState::kIdle, "", "");
  return self;
}

// Text from the mesh may be anything a publisher sent: it is repaired to valid UTF-8 here, once,
// before it reaches the dialogue, the prompt or a JSON library (docs/architecture.md, "Text at
// the boundaries").
Status AgentAdapter::subscribe(const std::shared_ptr<ndds::Participant>& participant) {
  using text::repair_utf8;
  auto utterances = ndds::Subscriber<nadine::Utterance>::create(participant, ndds::topics::kUtterance, [this](const nadine::Utterance& u) {
    const std::string state = u.turn_state().to_string();
    UtteranceIn in{repair_utf8(u.utterance_id()), repair_utf8(u.user_id().to_string()), repair_utf8(u.text()),
                   u.confidence(), true};
    if (state == "tentative") {
      on_tentative(std::move(in));
    } else if (state == "cancelled") {
      on_cancelled(in.utterance_id);
    } else if (u.is_final()) {
      on_final(std::move(in));  // "confirmed", or "" from a publisher that knows no tentative finals
    }
  });
  if (!utterances) return utterances.error();
  utterances_ = std::move(*utterances);
  auto users = ndds::Subscriber<nadine::UserState>::create(participant, ndds::topics::kUserState, [this](const nadine::UserState& s) {
    post(UserInfo{repair_utf8(s.user_id().to_string()), repair_utf8(s.name()), s.present(), s.is_new(),
                  repair_utf8(s.emotion().to_string()), s.emotion_confidence(), s.is_active_user()});
  });
  if (!users) return users.error();
  users_ = std::move(*users);
  auto affect = ndds::Subscriber<nadine::AffectState>::create(participant, ndds::topics::kAffectState, [this](const nadine::AffectState& s) {
    AffectInfo a;
    a.emotion = repair_utf8(s.emotion().label().to_string());
    a.intensity = s.emotion().intensity();
    a.mood_octant = repair_utf8(s.mood().octant().to_string());
    a.mood_strength = repair_utf8(s.mood().strength().to_string());
    a.known = true;
    manager_->on_affect(a);
  });
  if (!affect) return affect.error();
  affect_ = std::move(*affect);
  auto voice = ndds::Subscriber<nadine::VoiceActivity>::create(participant, ndds::topics::kVoiceActivity, [this](const nadine::VoiceActivity& v) {
    if (!v.speaking() || state_.load() != AgentState::kSpeaking) return;
    barge_in("the user speaks over the robot");  // an answer still being generated
    if (manager_->on_user_speaks_over()) log::info("barge-in: the user speaks over the robot's answer");
  });
  if (!voice) return voice.error();
  voice_ = std::move(*voice);
  auto speech = ndds::Subscriber<nadine::RobotSpeech>::create(participant, ndds::topics::kRobotSpeech, [this](const nadine::RobotSpeech& s) {
    if (s.state() == "finished" || s.state() == "interrupted")
      manager_->on_speech_finished(repair_utf8(s.response_id()), s.state() == "interrupted", repair_utf8(s.text()));
  });
  if (!speech) return speech.error();
  speech_ = std::move(*speech);
  auto memory_events = ndds::Subscriber<nadine::MemoryEvent>::create(participant, ndds::topics::kMemoryEvent, [this](const nadine::MemoryEvent& e) {
    if (e.kind() != "forget") return;
    const std::string user = repair_utf8(e.user_id().to_string());
    manager_->on_forget(user);
    if (auto forgot = turn_writer_->forget(user); !forgot) log::error("turn journal: cannot forget {}: {}", user, forgot.error().message);
  });
  if (!memory_events) return memory_events.error();
  memory_events_ = std::move(*memory_events);
  return {};
}

AgentAdapter::~AgentAdapter() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    if (in_flight_) in_flight_->cancel();
  }
  wake_.notify_all();
  if (worker_.joinable()) worker_.join();
  // The turns said so far still go out (journalled first), then the writer ends.
  turn_writer_.reset();
  memory_events_.reset();
  speech_.reset();
  voice_.reset();
  affect_.reset();
  users_.reset();
  utterances_.reset();
}

void AgentAdapter::barge_in(const char* why) {
  std::lock_guard lock(mutex_);
  if (in_flight_ && !in_flight_->cancelled()) {
    log::info("barge-in: {}", why);
    in_flight_->cancel();
  }
}

void AgentAdapter::on_tentative(UtteranceIn utterance) {
  auto speculation = std::make_shared<Speculation>(*this, utterance.utterance_id, utterance.text);
  {
    std::lock_guard lock(mutex_);
    if (speculation_) speculation_->cancel();  // superseded
    speculation_ = speculation;
  }
  post(SpeculativeJob{std::move(utterance), std::move(speculation)});
}

void AgentAdapter::on_cancelled(const std::string& utterance_id) {
  std::lock_guard lock(mutex_);
  if (!speculation_ || speculation_->utterance_id() != utterance_id) return;
  speculation_->cancel();
  if (in_flight_ && in_flight_speculation_ == speculation_) in_flight_->cancel();  // stop its LLM call
  speculation_.reset();
}

void AgentAdapter::on_final(UtteranceIn utterance) {
  {
    std::lock_guard lock(mutex_);
    if (speculation_) {
      const bool same = speculation_->same_turn(utterance.utterance_id, utterance.text);
      if (same) {
        // The answer already under way is the one: release it.
        speculation_->confirm();
        speculation_.reset();
        return;
      }
      log::info("utterance {}: the final text differs from the tentative one; answering it afresh",
                utterance.utterance_id);
      speculation_->cancel();
      speculation_.reset();
    }
  }
  post(std::move(utterance));
}

void AgentAdapter::post(Job job) {
  if (!std::holds_alternative<UserInfo>(job)) barge_in("a new utterance arrived");
  {
    std::lock_guard lock(mutex_);
    jobs_.push_back(std::move(job));
  }
  wake_.notify_all();
}

void AgentAdapter::run() {
  while (true) {
    Job job;
    std::shared_ptr<CancelToken> cancel;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
      if (stopping_) return;
      job = std::move(jobs_.front());
      jobs_.pop_front();
      cancel = std::make_shared<CancelToken>();
      in_flight_ = cancel;
      auto* speculative = std::get_if<SpeculativeJob>(&job);
      in_flight_speculation_ = speculative ? speculative->speculation : nullptr;
    }
    try {
      if (auto* u = std::get_if<UtteranceIn>(&job)) {
        manager_->handle_utterance(*u, *cancel);
      } else if (auto* s = std::get_if<SpeculativeJob>(&job)) {
        // Cancelled while it queued: nothing to prepare.
        if (s->speculation->outcome() != Speculation::Outcome::kCancelled)
          manager_->handle_utterance(s->utterance, *cancel, s->speculation.get());
      } else if (auto* user = std::get_if<UserInfo>(&job)) {
        manager_->on_user_state(*user);
      }
    } catch (const std::exception& e) {
      // One answer is lost, never the agent.
      log::error("turn failed: {}", e.what());
    }
    std::lock_guard lock(mutex_);
    in_flight_.reset();
    in_flight_speculation_.reset();
  }
}

void AgentAdapter::tick() { manager_->tick(); }

void AgentAdapter::on_segment(const ResponseSegment& s) {
  nadine::RobotResponse r;
  r.response_id(s.response_id);
  r.utterance_id(s.utterance_id);
  r.user_id(s.user_id);
  r.segment_index(s.segment_index);
  r.is_last_segment(s.is_last_segment);
  r.text(s.text);
  r.appraisal().emotion(s.emotion);
  r.appraisal().intensity(static_cast<float>(s.intensity));
  r.appraisal().cause_user_id(s.cause_user_id);
  r.category(s.category);
  r.gesture(s.gesture);
  for (const auto& t : s.tool_calls) {
    nadine::ToolUse use;
    use.name(t.name);
    use.arguments_json(t.arguments_json);
    use.error(t.error);
    use.elapsed_ms(static_cast<float>(t.elapsed_ms));
    r.tool_calls().push_back(use);
  }
  r.timings().contextualise_ms(static_cast<float>(s.timings.contextualise_ms));
  r.timings().retrieve_ms(static_cast<float>(s.timings.retrieve_ms));
  r.timings().first_token_ms(static_cast<float>(s.timings.first_token_ms));
  r.timings().tools_ms(static_cast<float>(s.timings.tools_ms));
  r.timings().total_ms(static_cast<float>(s.timings.total_ms));
  r.retrieved_json(s.retrieved_json);
  r.stamp(SystemClock::instance().now());
  responses_->write(r);
}

void AgentAdapter::on_turn(const TurnOut& t) { turn_writer_->write(t); }

void AgentAdapter::publish_turn(const TurnOut& t) {
  nadine::DialogueTurn turn;
  turn.turn_id(t.turn_id);
  turn.user_id(t.user_id);
  turn.session_id(t.session_id);
  turn.role(t.role);
  turn.text(t.text);
  turn.stamp_unix_ns(t.stamp_unix_ns);
  turn.session_end(t.session_end);
  turns_->write(turn);
}

void AgentAdapter::on_status(AgentState state, const std::string& user_id, const std::string& session_id) {
  if (state_.exchange(state) == state && state != AgentState::kIdle) return;
  nadine::AgentStatus s;
  s.state(to_string(state));
  s.user_id(user_id);
  s.session_id(session_id);
  s.stamp(SystemClock::instance().now());
  status_->write(s);
}

}  // namespace nadine::agent
