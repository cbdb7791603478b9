#include "nadine/dds/endpoint.h"

#include "nadine/common/log.h"
#include "nadine/dds/qos.h"

namespace nadine::dds {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {
eprosima::fastrtps::Duration_t to_duration(std::chrono::milliseconds ms) {
  return eprosima::fastrtps::Duration_t(static_cast<int32_t>(ms.count() / 1000),
                                        static_cast<uint32_t>((ms.count() % 1000) * 1000000));
}
}  // namespace

// ------------------------------------------------------------------------------------ writer

Status WriterBase::init(std::shared_ptr<Participant> participant, const TopicSpec& spec, TypeSupport type) {
  participant_ = std::move(participant);
  spec_ = &spec;
  auto topic = participant_->topic(spec, type);
  if (!topic) return topic.error();
  writer_ = participant_->publisher()->create_datawriter(*topic, writer_qos(spec.qos), this, StatusMask::all());
  if (writer_ == nullptr) return make_error(ErrorCode::kInternal, "cannot create a writer on " + std::string(spec.name));
  return {};
}

WriterBase::~WriterBase() {
  if (writer_ != nullptr) {
    writer_->set_listener(nullptr);
    participant_->publisher()->delete_datawriter(writer_);
  }
}

bool WriterBase::write_raw(void* sample) {
  if (writer_->write(sample)) return true;
  log::warn("DDS write on {} failed", spec_->name);
  return false;
}

bool WriterBase::dispose_raw(void* sample) {
  const auto handle = writer_->register_instance(sample);
  return writer_->dispose(sample, handle) == ReturnCode_t::RETCODE_OK;
}

int WriterBase::matched() const {
  std::lock_guard lock(mutex_);
  return matched_;
}

bool WriterBase::wait_for_matched(int count, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return matched_changed_.wait_for(lock, timeout, [&] { return matched_ >= count; });
}

bool WriterBase::wait_for_acknowledgments(std::chrono::milliseconds timeout) {
  return writer_->wait_for_acknowledgments(to_duration(timeout)) == ReturnCode_t::RETCODE_OK;
}

void WriterBase::assert_liveliness() { writer_->assert_liveliness(); }

void WriterBase::on_publication_matched(DataWriter*, const PublicationMatchedStatus& status) {
  std::lock_guard lock(mutex_);
  matched_ = status.current_count;
  matched_changed_.notify_all();
}

void WriterBase::on_offered_incompatible_qos(DataWriter*, const OfferedIncompatibleQosStatus& status) {
  participant_->counters().incompatible_qos++;
  log::error("{}: a reader requested an incompatible QoS (policy id {}, {} times)", spec_->name,
             status.last_policy_id, status.total_count);
}

void WriterBase::on_offered_deadline_missed(DataWriter*, const OfferedDeadlineMissedStatus& status) {
  participant_->counters().deadline_missed++;
  // Rate-limited: the first, then every 100th.
  if (status.total_count == 1 || status.total_count % 100 == 0) {
    log::warn("{}: writer missed its {} ms deadline ({} times)", spec_->name, spec_->qos.deadline_ms, status.total_count);
  }
}

void WriterBase::on_liveliness_lost(DataWriter*, const LivelinessLostStatus& status) {
  participant_->counters().liveliness_lost++;
  log::warn("{}: writer liveliness lost ({} times)", spec_->name, status.total_count);
}

// ------------------------------------------------------------------------------------ reader

Status ReaderBase::init(std::shared_ptr<Participant> participant, const TopicSpec& spec, TypeSupport type) {
  participant_ = std::move(participant);
  spec_ = &spec;
  auto topic = participant_->topic(spec, type);
  if (!topic) return topic.error();
  reader_ = participant_->subscriber()->create_datareader(*topic, reader_qos(spec.qos), this, StatusMask::all());
  if (reader_ == nullptr) return make_error(ErrorCode::kInternal, "cannot create a reader on " + std::string(spec.name));
  return {};
}

void ReaderBase::shutdown() {
  if (reader_ != nullptr) {
    reader_->set_listener(nullptr);
    participant_->subscriber()->delete_datareader(reader_);
    reader_ = nullptr;
  }
}

ReaderBase::~ReaderBase() { shutdown(); }

int ReaderBase::matched() const {
  std::lock_guard lock(mutex_);
  return matched_;
}

bool ReaderBase::wait_for_matched(int count, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return matched_changed_.wait_for(lock, timeout, [&] { return matched_ >= count; });
}

void ReaderBase::on_liveliness(std::function<void(int, int)> callback) {
  std::lock_guard lock(mutex_);
  liveliness_callback_ = std::move(callback);
}

void ReaderBase::on_subscription_matched(DataReader*, const SubscriptionMatchedStatus& status) {
  std::lock_guard lock(mutex_);
  matched_ = status.current_count;
  matched_changed_.notify_all();
}

void ReaderBase::on_requested_incompatible_qos(DataReader*, const RequestedIncompatibleQosStatus& status) {
  participant_->counters().incompatible_qos++;
  log::error("{}: a writer offers an incompatible QoS (policy id {}, {} times)", spec_->name, status.last_policy_id,
             status.total_count);
}

void ReaderBase::on_requested_deadline_missed(DataReader*, const RequestedDeadlineMissedStatus& status) {
  participant_->counters().deadline_missed++;
  if (status.total_count == 1 || status.total_count % 100 == 0) {
    log::warn("{}: no sample within the {} ms deadline ({} times)", spec_->name, spec_->qos.deadline_ms,
              status.total_count);
  }
}

void ReaderBase::on_liveliness_changed(DataReader*, const LivelinessChangedStatus& status) {
  std::function<void(int, int)> callback;
  {
    std::lock_guard lock(mutex_);
    callback = liveliness_callback_;
  }
  if (callback) callback(status.alive_count, status.not_alive_count);
}

void ReaderBase::on_sample_lost(DataReader*, const SampleLostStatus& status) {
  participant_->counters().samples_lost++;
  if (status.total_count == 1 || status.total_count % 100 == 0) {
    log::debug("{}: {} samples lost", spec_->name, status.total_count);
  }
}

}  // namespace nadine::dds
