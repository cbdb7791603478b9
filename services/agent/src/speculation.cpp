#include "nadine/agent/speculation.h"

#include <cctype>

namespace nadine::agent {

std::string normalise_words(const std::string& text) {
  std::string out;
  bool space = false;
  for (char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalnum(c) || c == '\'' || c >= 0x80) {
      if (space && !out.empty()) out += ' ';
      out += static_cast<char>(std::tolower(c));
      space = false;
    } else {
      space = true;
    }
  }
  return out;
}

Speculation::Speculation(DialogueSink& target, std::string utterance_id, std::string text)
    : target_(target), utterance_id_(std::move(utterance_id)), text_(std::move(text)) {}

bool Speculation::same_turn(const std::string& utterance_id, const std::string& text) const {
  return utterance_id == utterance_id_ && normalise_words(text) == normalise_words(text_);
}

void Speculation::deliver(const Item& item) {
  if (const auto* s = std::get_if<ResponseSegment>(&item)) {
    target_.on_segment(*s);
  } else if (const auto* t = std::get_if<TurnOut>(&item)) {
    target_.on_turn(*t);
  } else if (const auto* st = std::get_if<Status>(&item)) {
    target_.on_status(st->state, st->user_id, st->session_id);
  }
}

void Speculation::pass(Item item) {
  // Delivery happens under the lock, so held items and later ones reach the target in order.
  std::lock_guard lock(mutex_);
  switch (outcome_) {
    case Outcome::kPending: held_.push_back(std::move(item)); break;
    case Outcome::kConfirmed: deliver(item); break;
    case Outcome::kCancelled: break;
  }
}

void Speculation::confirm() {
  {
    std::lock_guard lock(mutex_);
    if (outcome_ != Outcome::kPending) return;
    outcome_ = Outcome::kConfirmed;
    for (const auto& item : held_) deliver(item);
    held_.clear();
  }
  decided_.notify_all();
}

void Speculation::cancel() {
  {
    std::lock_guard lock(mutex_);
    if (outcome_ != Outcome::kPending) return;
    outcome_ = Outcome::kCancelled;
    held_.clear();
  }
  decided_.notify_all();
}

Speculation::Outcome Speculation::outcome() const {
  std::lock_guard lock(mutex_);
  return outcome_;
}

Speculation::Outcome Speculation::wait(const CancelToken& cancel, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  std::unique_lock lock(mutex_);
  // The token has no waiter of its own: look at it every 10 ms.
  while (outcome_ == Outcome::kPending && !cancel.cancelled() && std::chrono::steady_clock::now() < until)
    decided_.wait_for(lock, std::chrono::milliseconds(10));
  if (outcome_ == Outcome::kPending) {
    outcome_ = Outcome::kCancelled;
    held_.clear();
  }
  return outcome_;
}

void Speculation::on_segment(const ResponseSegment& segment) { pass(segment); }
void Speculation::on_turn(const TurnOut& turn) { pass(turn); }
void Speculation::on_status(AgentState state, const std::string& user_id, const std::string& session_id) {
  pass(Status{state, user_id, session_id});
}

std::size_t Speculation::held() const {
  std::lock_guard lock(mutex_);
  return held_.size();
}

}  // namespace nadine::agent
