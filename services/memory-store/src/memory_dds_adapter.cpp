#include "memory_dds_adapter.h"

#include "nadine/common/log.h"
#include "nadine/dds/topics.h"
#include "nadine/text/utf8.h"

namespace nadine::memory {

Result<std::unique_ptr<MemoryDdsAdapter>> MemoryDdsAdapter::create(std::shared_ptr<dds::Participant> participant,
                                                                   MemoryStore& store) {
  std::unique_ptr<MemoryDdsAdapter> self(new MemoryDdsAdapter(store));
  MemoryDdsAdapter* raw = self.get();
  auto events = dds::Publisher<nadine::MemoryEvent>::create(participant, dds::topics::kMemoryEvent);
  if (!events) return events.error();
  self->events_ = std::move(events).value();
  store.set_event_listener([raw](const MemoryEvent& e) {
    nadine::MemoryEvent out;
    out.user_id(e.user_id);
    out.kind(e.kind == "segment" ? "segment_created" : e.kind);
    out.memory_id(std::to_string(e.memory_id));
    out.stamp(e.stamp_ns);
    raw->events_->write(out);
  });
  self->worker_ = std::thread([raw] { raw->run(); });
  auto turns = dds::Subscriber<nadine::DialogueTurn>::create(
      participant, dds::topics::kDialogueTurn, [raw](const nadine::DialogueTurn& t) {
        // Text at the boundaries (docs/architecture.md): every string repaired as the agent does, so
        // a turn with one bad byte is remembered rather than refused by the store.
        using text::repair_utf8;
        TurnInput in;
        in.turn_id = repair_utf8(t.turn_id());
        in.user_id = repair_utf8(t.user_id().to_string());
        in.session_id = repair_utf8(t.session_id());
        in.role = repair_utf8(t.role().to_string());
        in.text = repair_utf8(t.text());
        in.stamp_ns = t.stamp_unix_ns();
        in.session_end = t.session_end();
        raw->enqueue(std::move(in));
      });
  if (!turns) return turns.error();
  self->turns_ = std::move(turns).value();
  return self;
}

MemoryDdsAdapter::~MemoryDdsAdapter() {
  turns_.reset();  // no more callbacks into the inbox
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
  store_.set_event_listener({});
}

void MemoryDdsAdapter::enqueue(TurnInput turn) {
  ++received_;
  {
    std::lock_guard lock(mu_);
    inbox_.push_back(std::move(turn));
  }
  cv_.notify_one();
}

std::int64_t MemoryDdsAdapter::turns_processed() const {
  std::lock_guard lock(mu_);
  return processed_;
}

bool MemoryDdsAdapter::wait_for_processed(std::int64_t count, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mu_);
  return processed_cv_.wait_for(lock, timeout, [&] { return processed_ >= count; });
}

void MemoryDdsAdapter::run() {
  while (true) {
    std::vector<TurnInput> batch;
    {
      std::unique_lock lock(mu_);
      cv_.wait(lock, [&] { return stopping_ || !inbox_.empty(); });
      if (inbox_.empty() && stopping_) return;
      while (!inbox_.empty() && batch.size() < 256) {
        batch.push_back(std::move(inbox_.front()));
        inbox_.pop_front();
      }
    }
    process(batch);
    {
      std::lock_guard lock(mu_);
      processed_ += static_cast<std::int64_t>(batch.size());
    }
    processed_cv_.notify_all();
  }
}

void MemoryDdsAdapter::store_turns(const std::vector<TurnInput>& dialogue) {
  if (dialogue.empty()) return;
  auto r = store_.append_turns(dialogue);
  if (!r) {
    // One bad turn must not lose the others of the batch: retry them one by one.
    for (const auto& t : dialogue) {
      auto single = store_.append_turns({t});
      if (!single) log::warn("dialogue/turn {} refused: {}", t.turn_id, single.error().message);
    }
  }
}

void MemoryDdsAdapter::process(std::vector<TurnInput>& batch) {
  // The agent closes a session with an "event" turn (no text to remember): close the session's
  // partial window instead of storing it. Order matters: the turns before the event in this batch
  // are stored first, or the session would be closed before its last turns arrive.
  std::vector<TurnInput> dialogue;
  for (auto& t : batch) {
    if (t.role != "event") {
      dialogue.push_back(std::move(t));
      continue;
    }
    if (!t.session_end) continue;
    store_turns(dialogue);
    dialogue.clear();
    auto closed = store_.end_session(t.user_id, t.session_id);
    if (!closed) log::warn("closing session {} failed: {}", t.session_id, closed.error().message);
  }
  store_turns(dialogue);
}

}  // namespace nadine::memory
