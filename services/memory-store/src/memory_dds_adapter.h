#pragma once
// Binds the store to DDS: dialogue/turn in (idempotent by turn id, so a restarted store catches up
// from the transient-local history), memory/event out (new segments and forgotten users).
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>

#include "nadine/dds/endpoint.h"
#include "nadine/memory/memory_store.h"

namespace nadine::memory {

class MemoryDdsAdapter {
 public:
  static Result<std::unique_ptr<MemoryDdsAdapter>> create(std::shared_ptr<dds::Participant> participant, MemoryStore& store);
  ~MemoryDdsAdapter();

  std::int64_t turns_received() const { return received_; }

 private:
  explicit MemoryDdsAdapter(MemoryStore& store) : store_(store) {}
  void enqueue(TurnInput turn);
  void run();  // the ingest thread: DDS callbacks only queue

  MemoryStore& store_;
  std::unique_ptr<dds::Publisher<nadine::MemoryEvent>> events_;
  std::unique_ptr<dds::Subscriber<nadine::DialogueTurn>> turns_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<TurnInput> inbox_;
  bool stopping_ = false;
  std::atomic<std::int64_t> received_{0};
  std::thread worker_;
};

}  // namespace nadine::memory
