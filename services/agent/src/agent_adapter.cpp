#include "agent_adapter.h"

#include "nadine/common/log.h"

namespace nadine::agent {

namespace ndds = nadine::dds;

AgentAdapter::AgentAdapter(std::shared_ptr<ndds::Participant> participant, const AgentConfig& config, LlmPort& llm,
                           ToolsPort& tools, MemoryPort& memory, const std::string& data_dir) {
  manager_ = std::make_unique<DialogueManager>(config, llm, tools, memory, *this, SystemClock::instance(), data_dir);
  responses_ = ndds::Publisher<nadine::RobotResponse>::create(participant, ndds::topics::kRobotResponse).value();
  turns_ = ndds::Publisher<nadine::DialogueTurn>::create(participant, ndds::topics::kDialogueTurn).value();
  open_journal(config, data_dir);
  turn_writer_ = std::thread([this] { run_turn_writer(); });
  status_ = ndds::Publisher<nadine::AgentStatus>::create(participant, ndds::topics::kAgentStatus).value();
  worker_ = std::thread([this] { run(); });
  utterances_ = ndds::Subscriber<nadine::Utterance>::create(participant, ndds::topics::kUtterance, [this](const nadine::Utterance& u) {
                  if (!u.is_final()) return;
                  post(UtteranceIn{u.utterance_id(), u.user_id().to_string(), u.text(), u.confidence(), true});
                }).value();
  users_ = ndds::Subscriber<nadine::UserState>::create(participant, ndds::topics::kUserState, [this](const nadine::UserState& s) {
             post(UserInfo{s.user_id().to_string(), s.name(), s.present(), s.is_new(), s.emotion().to_string(),
                           s.emotion_confidence(), s.is_active_user()});
           }).value();
  affect_ = ndds::Subscriber<nadine::AffectState>::create(participant, ndds::topics::kAffectState, [this](const nadine::AffectState& s) {
              AffectInfo a;
              a.emotion = s.emotion().label().to_string();
              a.intensity = s.emotion().intensity();
              a.mood_octant = s.mood().octant().to_string();
              a.mood_strength = s.mood().strength().to_string();
              a.known = true;
              manager_->on_affect(a);
            }).value();
  voice_ = ndds::Subscriber<nadine::VoiceActivity>::create(participant, ndds::topics::kVoiceActivity, [this](const nadine::VoiceActivity& v) {
             if (!v.speaking() || state_.load() != AgentState::kSpeaking) return;
             barge_in("the user speaks over the robot");        // an answer still being generated
             if (manager_->on_user_speaks_over()) log::info("barge-in: the user speaks over the robot's answer");
           }).value();
  speech_ = ndds::Subscriber<nadine::RobotSpeech>::create(participant, ndds::topics::kRobotSpeech, [this](const nadine::RobotSpeech& s) {
              if (s.state() == "finished" || s.state() == "interrupted")
                manager_->on_speech_finished(s.response_id(), s.state() == "interrupted", s.text());
            }).value();
  memory_events_ = ndds::Subscriber<nadine::MemoryEvent>::create(participant, ndds::topics::kMemoryEvent, [this](const nadine::MemoryEvent& e) {
                     if (e.kind() != "forget") return;
                     manager_->on_forget(e.user_id().to_string());
                     if (journal_) {
                       if (auto forgot = journal_->forget(e.user_id().to_string()); !forgot)
                         log::error("turn journal: cannot forget {}: {}", e.user_id().to_string(), forgot.error().message);
                     }
                   }).value();
  on_status(AgentState::kIdle, "", "");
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
  {
    std::lock_guard lock(turns_mutex_);
    turns_stopping_ = true;
  }
  turns_wake_.notify_all();
  if (turn_writer_.joinable()) turn_writer_.join();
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

void AgentAdapter::post(Job job) {
  if (std::holds_alternative<UtteranceIn>(job)) barge_in("a new utterance arrived");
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
    }
    try {
      if (auto* u = std::get_if<UtteranceIn>(&job)) {
        manager_->handle_utterance(*u, *cancel);
      } else if (auto* user = std::get_if<UserInfo>(&job)) {
        manager_->on_user_state(*user);
      }
    } catch (const std::exception& e) {
      // One answer is lost, never the agent.
      log::error("turn failed: {}", e.what());
    }
    std::lock_guard lock(mutex_);
    in_flight_.reset();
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

void AgentAdapter::open_journal(const AgentConfig& config, const std::string& data_dir) {
  if (config.journal_turns <= 0) return;
  if (data_dir.empty()) {
    log::warn("turn journal off: no data folder");
    return;
  }
  TurnJournalOptions options;
  options.keep_turns = static_cast<std::size_t>(config.journal_turns);
  options.max_age_ns = static_cast<Nanos>(config.journal_max_age_s) * kNanosPerSecond;
  auto opened = TurnJournal::open(data_dir + "/agent_turns.jsonl", options);
  if (!opened) {
    // Degraded, not dead: turns still go out, only the replay after a crash is lost.
    log::error("turn journal off: {}", opened.error().message);
    return;
  }
  journal_ = std::move(*opened);
  // What the last run published may never have reached memory-store (it matched the old writer
  // late, or not at all): say it again. Known turn ids are no-ops there.
  const std::vector<TurnOut> replay = journal_->recent(wall_clock_now());
  for (const auto& t : replay) write_turn(t);
  log::info("turn journal {}: {} turns republished ({} lines, {} corrupt skipped)", journal_->path(), replay.size(),
            journal_->lines_in_file(), journal_->skipped_lines());
}

void AgentAdapter::on_turn(const TurnOut& t) {
  {
    std::lock_guard lock(turns_mutex_);
    turns_queue_.push_back(t);
  }
  turns_wake_.notify_one();
}

void AgentAdapter::run_turn_writer() {
  while (true) {
    std::vector<TurnOut> batch;
    {
      std::unique_lock lock(turns_mutex_);
      turns_wake_.wait(lock, [&] { return turns_stopping_ || !turns_queue_.empty(); });
      if (turns_queue_.empty()) return;  // stopping, and nothing left to say
      batch.assign(std::make_move_iterator(turns_queue_.begin()), std::make_move_iterator(turns_queue_.end()));
      turns_queue_.clear();
    }
    // On disk first: a turn the agent dies with is republished at the next start.
    if (journal_) {
      if (auto logged = journal_->append(batch); !logged) {
        const long before = journal_failures_;
        journal_failures_ += static_cast<long>(batch.size());
        if (before == 0 || before / 100 != journal_failures_ / 100)
          log::warn("turn journal append failed ({} turns unjournalled so far): {}", journal_failures_,
                    logged.error().message);
      }
    }
    for (const auto& t : batch) write_turn(t);
  }
}

void AgentAdapter::write_turn(const TurnOut& t) {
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
