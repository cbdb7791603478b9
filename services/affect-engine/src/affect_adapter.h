#pragma once
// AffectAdapter: binds AffectService to DDS. DDS listener threads only queue the inputs; one
// processing thread (run_until_stopped, or a test calling process()) owns the service, feeds the
// inputs in with their arrival time, runs due ticks and publishes affect/state.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <variant>

#include "nadine/affect/affect_service.h"
#include "nadine/common/clock.h"
#include "nadine/common/result.h"
#include "nadine/dds/endpoint.h"

namespace nadine::affect {

class AffectAdapter {
 public:
  static Result<std::unique_ptr<AffectAdapter>> create(std::shared_ptr<dds::Participant> participant,
                                                       const AffectConfig& config, const Clock& clock);
  ~AffectAdapter();

  // Feeds every queued input in, runs due ticks and publishes if there is something to publish.
  // Returns true if it published.
  bool process();
  // Waits until an input arrives, poll() has work (next_wakeup) or `max_wait` passed.
  void wait_for_work(std::chrono::milliseconds max_wait);
  // process() / wait_for_work() until nadine::stop_requested().
  void run_until_stopped();

  // Call from the processing thread only (before run_until_stopped or after it returned).
  Status restore(const EngineState& state) { return service_.restore(state); }
  EngineState save_state() const { return service_.save_state(); }

  std::int64_t published() const { return published_; }
  std::int64_t inputs_received() const;
  const AffectService& service() const { return service_; }

  // The affect/state message of a snapshot.
  static nadine::AffectState to_message(const AffectSnapshot& snapshot, Nanos stamp);

 private:
  struct QueuedAppraisal {
    Appraisal appraisal;
    Nanos received;
  };
  struct QueuedPerception {
    PerceivedEmotion perceived;
    Nanos received;
  };
  using Input = std::variant<QueuedAppraisal, QueuedPerception>;

  AffectAdapter(const AffectConfig& config, const Clock& clock);
  void enqueue(Input input);

  const Clock& clock_;
  AffectService service_;
  std::unique_ptr<dds::Publisher<nadine::AffectState>> publisher_;
  std::unique_ptr<dds::Subscriber<nadine::RobotResponse>> responses_;
  std::unique_ptr<dds::Subscriber<nadine::UserState>> users_;

  mutable std::mutex inbox_mutex_;
  std::condition_variable inbox_ready_;
  std::deque<Input> inbox_;
  std::int64_t inputs_received_ = 0;
  std::int64_t published_ = 0;
};

}  // namespace nadine::affect
