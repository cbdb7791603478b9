#pragma once
// Binds the dialogue manager to DDS: perception and affect in, responses, turns and status out.
// One worker thread answers utterances in order; a new utterance or the user's voice while the
// robot thinks or speaks is a barge-in and cancels the turn in flight.
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>
#include <variant>

#include "nadine/agent/dialogue_manager.h"
#include "nadine/agent/speculation.h"
#include "nadine/agent/turn_writer.h"
#include "nadine/dds/endpoint.h"

namespace nadine::agent {

class AgentAdapter final : public DialogueSink {
 public:
  // Creates the endpoints and starts the worker; an endpoint that cannot be created is an error.
  static Result<std::unique_ptr<AgentAdapter>> create(std::shared_ptr<dds::Participant> participant,
                                                      const AgentConfig& config, LlmPort& llm, ToolsPort& tools,
                                                      MemoryPort& memory, const std::string& data_dir);
  ~AgentAdapter() override;
  void tick();

  void on_segment(const ResponseSegment& segment) override;
  void on_turn(const TurnOut& turn) override;
  void on_status(AgentState state, const std::string& user_id, const std::string& session_id) override;

 private:
  // A tentative final answered ahead, held by its speculation until confirmed or cancelled.
  struct SpeculativeJob {
    UtteranceIn utterance;
    std::shared_ptr<Speculation> speculation;
  };
  using Job = std::variant<UtteranceIn, UserInfo, SpeculativeJob>;
  AgentAdapter() = default;
  Status subscribe(const std::shared_ptr<dds::Participant>& participant);
  void post(Job job);
  void run();
  void barge_in(const char* why);
  // perception/utterance by turn_state (asr-bridge README): tentative, cancelled, final.
  void on_tentative(UtteranceIn utterance);
  void on_cancelled(const std::string& utterance_id);
  void on_final(UtteranceIn utterance);
  void publish_turn(const TurnOut& turn);

  std::unique_ptr<DialogueManager> manager_;
  std::unique_ptr<TurnWriter> turn_writer_;
  std::unique_ptr<dds::Publisher<nadine::RobotResponse>> responses_;
  std::unique_ptr<dds::Publisher<nadine::DialogueTurn>> turns_;
  std::unique_ptr<dds::Publisher<nadine::AgentStatus>> status_;
  std::unique_ptr<dds::Subscriber<nadine::Utterance>> utterances_;
  std::unique_ptr<dds::Subscriber<nadine::UserState>> users_;
  std::unique_ptr<dds::Subscriber<nadine::AffectState>> affect_;
  std::unique_ptr<dds::Subscriber<nadine::VoiceActivity>> voice_;
  std::unique_ptr<dds::Subscriber<nadine::RobotSpeech>> speech_;
  std::unique_ptr<dds::Subscriber<nadine::MemoryEvent>> memory_events_;

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Job> jobs_;
  std::shared_ptr<CancelToken> in_flight_;
  std::shared_ptr<Speculation> speculation_;           // the newest tentative utterance, until decided
  std::shared_ptr<Speculation> in_flight_speculation_;  // the one the worker is answering
  std::atomic<AgentState> state_{AgentState::kIdle};
  bool stopping_ = false;
  std::thread worker_;
};

}  // namespace nadine::agent
