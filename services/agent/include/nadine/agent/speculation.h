#pragma once
// A speculative answer: asr-bridge published a tentative final (a candidate end of turn), the
// agent starts retrieval and the LLM at once, and everything the turn would send out (the user
// turn, the status, the reply's segments) is held here until the turn is confirmed. Confirmed:
// what was held goes out in order and the rest passes straight through. Cancelled (the person
// went on speaking, or the confirmed text differs): everything held is dropped and nothing more
// gets through, so nothing is spoken, journalled or stored. One object per tentative utterance;
// thread-safe (confirm/cancel come from the DDS thread, the turn runs on the agent's worker).
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <variant>
#include <vector>

#include "nadine/agent/dialogue_manager.h"

namespace nadine::agent {

class Speculation final : public DialogueSink {
 public:
  enum class Outcome { kPending, kConfirmed, kCancelled };

  Speculation(DialogueSink& target, std::string utterance_id, std::string text);

  const std::string& utterance_id() const { return utterance_id_; }
  const std::string& text() const { return text_; }
  // Whether a confirmed final with this id and text is the same turn (case, spaces and
  // punctuation aside: the recogniser's final pass may differ in those only).
  bool same_turn(const std::string& utterance_id, const std::string& text) const;

  // Releases what was held; later output passes through. No effect once cancelled.
  void confirm();
  // Drops what was held and everything later. No effect once confirmed.
  void cancel();
  Outcome outcome() const;
  // Blocks until confirmed or cancelled, `cancel` is set, or `timeout` passes (then cancels:
  // a turn never confirmed is never spoken).
  Outcome wait(const CancelToken& cancel, std::chrono::milliseconds timeout);

  void on_segment(const ResponseSegment& segment) override;
  void on_turn(const TurnOut& turn) override;
  void on_status(AgentState state, const std::string& user_id, const std::string& session_id) override;

  std::size_t held() const;

 private:
  struct Status {
    AgentState state;
    std::string user_id, session_id;
  };
  using Item = std::variant<ResponseSegment, TurnOut, Status>;
  void deliver(const Item& item);
  void pass(Item item);

  DialogueSink& target_;
  const std::string utterance_id_, text_;
  mutable std::mutex mutex_;
  std::condition_variable decided_;
  Outcome outcome_ = Outcome::kPending;
  std::vector<Item> held_;
};

// "Are you a robot?" and "are you a robot" are the same words.
std::string normalise_words(const std::string& text);

}  // namespace nadine::agent
