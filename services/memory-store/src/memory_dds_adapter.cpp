#include "memory_dds_adapter.h"

#include "nadine/common/log.h"
#include "nadine/dds/topics.h"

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
        TurnInput in;
        in.turn_id = t.turn_id();
        in.user_id = t.user_id().to_string();
        in.session_id = t.session_id();
        in.role = t.role().to_string();
        in.text = t.text();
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
    // The agent closes a session with an "event" turn (no text to remember): close the
    // session's partial window instead of storing it.
    std::vector<TurnInput> dialogue;
    for (auto& t : batch) {
      if (t.role == "event") {
        if (t.session_end) {
          auto closed = store_.end_session(t.user_id, t.session_id);
          if (!closed) log::warn("closing session {} failed: {}", t.session_id, closed.error().message);
        }
        continue;
      }
      dialogue.push_back(std::move(t));
    }
    batch = std::move(dialogue);
    if (batch.empty()) continue;
    auto r = store_.append_turns(batch);
    if (!r) {
      // One bad turn must not lose the others of the batch: retry them one by one.
      for (const auto& t : batch) {
        auto single = store_.append_turns({t});
        if (!single) log::warn("dialogue/turn {} refused: {}", t.turn_id, single.error().message);
      }
    }
  }
}

}  // namespace nadine::memory
