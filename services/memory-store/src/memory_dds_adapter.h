#pragma once
// Binds the store to DDS: dialogue/turn in (idempotent by turn id, so a restarted store catches up
// from the transient-local history), memory/event out (new segments and forgotten users).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "nadine/dds/endpoint.h"
#include "nadine/memory/memory_store.h"

namespace nadine::memory {

class MemoryDdsAdapter {
 public:
  static Result<std::unique_ptr<MemoryDdsAdapter>> create(std::shared_ptr<dds::Participant> participant, MemoryStore& store);
  ~MemoryDdsAdapter();

  std::int64_t turns_received() const { return received_; }
  // Turns taken off the inbox and handed to the store (stored, duplicate, refused or an event).
  std::int64_t turns_processed() const;
  // Blocks until at least `count` turns have been processed; false on timeout (tests).
  bool wait_for_processed(std::int64_t count, std::chrono::milliseconds timeout) const;

 private:
  explicit MemoryDdsAdapter(MemoryStore& store) : store_(store) {}
  void enqueue(TurnInput turn);
  void run();  // the ingest thread: DDS callbacks only queue
  void process(std::vector<TurnInput>& batch);
  void store_turns(const std::vector<TurnInput>& dialogue);

  MemoryStore& store_;
  std::unique_ptr<dds::Publisher<nadine::MemoryEvent>> events_;
  std::unique_ptr<dds::Subscriber<nadine::DialogueTurn>> turns_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  mutable std::condition_variable processed_cv_;
  std::deque<TurnInput> inbox_;
  bool stopping_ = false;
  std::int64_t processed_ = 0;  // guarded by mu_
  std::atomic<std::int64_t> received_{0};
  std::thread worker_;
};

}  // namespace nadine::memory
