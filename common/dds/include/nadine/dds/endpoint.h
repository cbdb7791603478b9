#pragma once
// Typed DDS writers and readers over the topic table. The untyped work lives in WriterBase and
// ReaderBase (endpoint.cpp); the templates only add the type. The participant's vendor decides
// which middleware carries them: Fast DDS entities, or Cyclone DDS entities (src/cyclone/) that
// carry the same fastddsgen types' bytes.
//
//   auto participant = Participant::create(domain, "affect-engine").value();
//   auto pub = Publisher<nadine::AffectState>::create(participant, topics::kAffectState).value();
//   pub->write(state);
//   auto sub = Subscriber<nadine::RobotResponse>::create(participant, topics::kRobotResponse,
//                  [](const nadine::RobotResponse& r) { ... }).value();   // called on a DDS thread
//   auto queue = Subscriber<nadine::Utterance>::create(participant, topics::kUtterance).value();
//   std::optional<nadine::Utterance> next = queue->wait_next(std::chrono::seconds(2));
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "nadine/dds/participant.h"
#include "nadine/dds/type_support.h"

namespace nadine::dds {

namespace cyclone {
class WriterEntity;
class ReaderEntity;
}  // namespace cyclone

// What a reader's drain takes samples from, one at a time, whatever the vendor.
class SampleSource {
 public:
  enum class Taken { kValid, kInvalid, kNone };  // kInvalid: a dispose or unregister, no data
  virtual Taken take_next(void* sample) = 0;

 protected:
  ~SampleSource() = default;
};

class WriterBase : private eprosima::fastdds::dds::DataWriterListener {
 public:
  ~WriterBase() override;
  const TopicSpec& spec() const { return *spec_; }
  int matched() const;
  // Blocks until at least `count` readers matched, or the timeout passed.
  bool wait_for_matched(int count, std::chrono::milliseconds timeout) const;
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout);
  void assert_liveliness();

 protected:
  WriterBase();
  Status init(std::shared_ptr<Participant> participant, const TopicSpec& spec,
              eprosima::fastdds::dds::TypeSupport type);
  bool write_raw(void* sample);
  bool dispose_raw(void* sample);

 private:
  friend class cyclone::WriterEntity;
  // What either vendor's listener reports, counted and logged alike.
  void handle_matched(int current_count);
  void handle_incompatible_qos(int policy_id, int total_count);
  void handle_deadline_missed(int total_count);
  void handle_liveliness_lost(int total_count);

  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& status) override;
  void on_offered_incompatible_qos(eprosima::fastdds::dds::DataWriter*,
                                   const eprosima::fastdds::dds::OfferedIncompatibleQosStatus& status) override;
  void on_offered_deadline_missed(eprosima::fastdds::dds::DataWriter*,
                                  const eprosima::fastdds::dds::OfferedDeadlineMissedStatus& status) override;
  void on_liveliness_lost(eprosima::fastdds::dds::DataWriter*,
                          const eprosima::fastdds::dds::LivelinessLostStatus& status) override;

  std::shared_ptr<Participant> participant_;
  const TopicSpec* spec_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::unique_ptr<cyclone::WriterEntity> cyclone_;
  mutable std::mutex mutex_;
  mutable std::condition_variable matched_changed_;
  int matched_ = 0;
};

template <class T>
class Publisher final : public WriterBase {
 public:
  static Result<std::unique_ptr<Publisher<T>>> create(std::shared_ptr<Participant> participant,
                                                      const TopicSpec& spec) {
    std::unique_ptr<Publisher<T>> self(new Publisher<T>());
    Status status = self->init(std::move(participant), spec,
                               eprosima::fastdds::dds::TypeSupport(new typename TypeSupportOf<T>::PubSub()));
    if (!status) return status.error();
    return self;
  }
  // False (and a log line) when the middleware refused the sample.
  bool write(const T& sample) { return write_raw(const_cast<T*>(&sample)); }
  // Keyed topics: the instance of `sample`'s key is gone (a user left, a service stopped).
  bool dispose(const T& sample) { return dispose_raw(const_cast<T*>(&sample)); }

 private:
  Publisher() = default;
};

// Samples that were received with their reception time (monotonic ns).
class ReaderBase : private eprosima::fastdds::dds::DataReaderListener {
 public:
  ~ReaderBase() override;
  const TopicSpec& spec() const { return *spec_; }
  int matched() const;
  bool wait_for_matched(int count, std::chrono::milliseconds timeout) const;
  // Liveliness of the matched writers changed (for heartbeat monitors): alive and not-alive counts.
  void on_liveliness(std::function<void(int alive, int not_alive)> callback);

 protected:
  ReaderBase();
  Status init(std::shared_ptr<Participant> participant, const TopicSpec& spec,
              eprosima::fastdds::dds::TypeSupport type);
  // Detaches the listener; the typed destructor calls it before its members go away.
  void shutdown();
  // Takes every waiting sample from `source`. It may run before the reader's creation has returned
  // (transient-local data is delivered at once), so the source wraps the reader the middleware names.
  virtual void drain(SampleSource& source) = 0;

 private:
  friend class cyclone::ReaderEntity;
  void handle_matched(int current_count);
  void handle_incompatible_qos(int policy_id, int total_count);
  void handle_deadline_missed(int total_count);
  void handle_liveliness_changed(int alive_count, int not_alive_count);
  void handle_sample_lost(int total_count);

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override;
  void on_requested_incompatible_qos(eprosima::fastdds::dds::DataReader*,
                                     const eprosima::fastdds::dds::RequestedIncompatibleQosStatus& status) override;
  void on_requested_deadline_missed(eprosima::fastdds::dds::DataReader*,
                                    const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& status) override;
  void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                             const eprosima::fastdds::dds::LivelinessChangedStatus& status) override;
  void on_sample_lost(eprosima::fastdds::dds::DataReader*,
                      const eprosima::fastdds::dds::SampleLostStatus& status) override;

  std::shared_ptr<Participant> participant_;
  const TopicSpec* spec_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::unique_ptr<cyclone::ReaderEntity> cyclone_;
  mutable std::mutex mutex_;
  mutable std::condition_variable matched_changed_;
  int matched_ = 0;
  std::function<void(int, int)> liveliness_callback_;
};

template <class T>
class Subscriber final : public ReaderBase {
 public:
  using Callback = std::function<void(const T&)>;

  // With a callback, every valid sample is handed to it on a DDS listener thread (keep it short).
  // Without one, samples queue up (at most `queue_limit`, oldest dropped) for wait_next/take_all.
  static Result<std::unique_ptr<Subscriber<T>>> create(std::shared_ptr<Participant> participant,
                                                       const TopicSpec& spec, Callback callback = {},
                                                       std::size_t queue_limit = 10000) {
    std::unique_ptr<Subscriber<T>> self(new Subscriber<T>());
    self->callback_ = std::move(callback);
    self->queue_limit_ = queue_limit;
    Status status = self->init(std::move(participant), spec,
                               eprosima::fastdds::dds::TypeSupport(new typename TypeSupportOf<T>::PubSub()));
    if (!status) return status.error();
    return self;
  }
  ~Subscriber() override { shutdown(); }

  std::optional<T> wait_next(std::chrono::milliseconds timeout) {
    std::unique_lock lock(queue_mutex_);
    if (!queue_ready_.wait_for(lock, timeout, [&] { return !queue_.empty(); })) return std::nullopt;
    T sample = std::move(queue_.front());
    queue_.pop_front();
    return sample;
  }
  // Waits for the first queued sample for which `match` is true, dropping the others before it.
  std::optional<T> wait_for(std::function<bool(const T&)> match, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (true) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= end) return std::nullopt;
      auto next = wait_next(std::chrono::duration_cast<std::chrono::milliseconds>(end - now));
      if (!next) return std::nullopt;
      if (match(*next)) return next;
    }
  }
  std::vector<T> take_all() {
    std::lock_guard lock(queue_mutex_);
    std::vector<T> out(std::make_move_iterator(queue_.begin()), std::make_move_iterator(queue_.end()));
    queue_.clear();
    return out;
  }

 private:
  Subscriber() = default;
  void drain(SampleSource& source) override {
    T sample;
    while (true) {
      const SampleSource::Taken taken = source.take_next(&sample);
      if (taken == SampleSource::Taken::kNone) break;
      if (taken == SampleSource::Taken::kInvalid) continue;
      if (callback_) {
        callback_(sample);
      } else {
        std::lock_guard lock(queue_mutex_);
        queue_.push_back(sample);
        if (queue_.size() > queue_limit_) queue_.pop_front();
        queue_ready_.notify_all();
      }
    }
  }

  Callback callback_;
  std::size_t queue_limit_ = 10000;
  std::mutex queue_mutex_;
  std::condition_variable queue_ready_;
  std::deque<T> queue_;
};

}  // namespace nadine::dds
