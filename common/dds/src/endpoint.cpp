#include "nadine/dds/endpoint.h"

#include "nadine/common/log.h"
#include "nadine/dds/qos.h"
// Cyclone last: its headers define PID_* macros that break Fast DDS's enums.
#include "cyclone/cyclone_backend.h"

namespace nadine::dds {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {
eprosima::fastrtps::Duration_t to_duration(std::chrono::milliseconds ms) {
  return eprosima::fastrtps::Duration_t(static_cast<int32_t>(ms.count() / 1000),
                                        static_cast<uint32_t>((ms.count() % 1000) * 1000000));
}

// The type is checked before any cache, so a second endpoint of the wrong type is refused too.
Status check_type(const TopicSpec& spec, const TypeSupport& type) {
  if (type.get_type_name() != spec.type_name) {
    return make_error(ErrorCode::kInvalidArgument, "topic " + std::string(spec.name) + " carries " +
                                                       std::string(spec.type_name) + ", not " + type.get_type_name());
  }
  return {};
}

class FastDdsSource final : public SampleSource {
 public:
  explicit FastDdsSource(DataReader* reader) : reader_(reader) {}
  Taken take_next(void* sample) override {
    SampleInfo info;
    if (reader_->take_next_sample(sample, &info) != ReturnCode_t::RETCODE_OK) return Taken::kNone;
    return info.valid_data ? Taken::kValid : Taken::kInvalid;
  }

 private:
  DataReader* reader_;
};
}  // namespace

// ------------------------------------------------------------------------------------ writer

WriterBase::WriterBase() = default;

Status WriterBase::init(std::shared_ptr<Participant> participant, const TopicSpec& spec, TypeSupport type) {
  participant_ = std::move(participant);
  spec_ = &spec;
  if (participant_->vendor() == Vendor::kCycloneDds) {
    if (auto ok = check_type(spec, type); !ok) return ok;
    auto entity = cyclone::WriterEntity::create(*participant_->cyclone(), spec, type, this);
    if (!entity) return entity.error();
    cyclone_ = std::move(entity).value();
    return {};
  }
  auto topic = participant_->topic(spec, type);
  if (!topic) return topic.error();
  writer_ = participant_->publisher()->create_datawriter(*topic, writer_qos(spec.qos), this, StatusMask::all());
  if (writer_ == nullptr) return make_error(ErrorCode::kInternal, "cannot create a writer on " + std::string(spec.name));
  return {};
}

WriterBase::~WriterBase() {
  cyclone_.reset();
  if (writer_ != nullptr) {
    writer_->set_listener(nullptr);
    participant_->publisher()->delete_datawriter(writer_);
  }
}

bool WriterBase::write_raw(void* sample) {
  if (cyclone_) return cyclone_->write(sample);
  if (writer_->write(sample)) return true;
  log::warn("DDS write on {} failed", spec_->name);
  return false;
}

bool WriterBase::dispose_raw(void* sample) {
  if (cyclone_) return cyclone_->dispose(sample);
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
  if (cyclone_) return cyclone_->wait_for_acknowledgments(timeout);
  return writer_->wait_for_acknowledgments(to_duration(timeout)) == ReturnCode_t::RETCODE_OK;
}

void WriterBase::assert_liveliness() {
  if (cyclone_) {
    cyclone_->assert_liveliness();
    return;
  }
  writer_->assert_liveliness();
}

void WriterBase::handle_matched(int current_count) {
  std::lock_guard lock(mutex_);
  matched_ = current_count;
  matched_changed_.notify_all();
}

void WriterBase::handle_incompatible_qos(int policy_id, int total_count) {
  participant_->counters().incompatible_qos++;
  log::error("{}: a reader requested an incompatible QoS (policy id {}, {} times)", spec_->name, policy_id,
             total_count);
}

void WriterBase::handle_deadline_missed(int total_count) {
  participant_->counters().deadline_missed++;
  // Rate-limited: the first, then every 100th.
  if (total_count == 1 || total_count % 100 == 0) {
    log::warn("{}: writer missed its {} ms deadline ({} times)", spec_->name, spec_->qos.deadline_ms, total_count);
  }
}

void WriterBase::handle_liveliness_lost(int total_count) {
  participant_->counters().liveliness_lost++;
  log::warn("{}: writer liveliness lost ({} times)", spec_->name, total_count);
}

void WriterBase::on_publication_matched(DataWriter*, const PublicationMatchedStatus& status) {
  handle_matched(status.current_count);
}

void WriterBase::on_offered_incompatible_qos(DataWriter*, const OfferedIncompatibleQosStatus& status) {
  handle_incompatible_qos(static_cast<int>(status.last_policy_id), status.total_count);
}

void WriterBase::on_offered_deadline_missed(DataWriter*, const OfferedDeadlineMissedStatus& status) {
  handle_deadline_missed(status.total_count);
}

void WriterBase::on_liveliness_lost(DataWriter*, const LivelinessLostStatus& status) {
  handle_liveliness_lost(status.total_count);
}

// ------------------------------------------------------------------------------------ reader

ReaderBase::ReaderBase() = default;

Status ReaderBase::init(std::shared_ptr<Participant> participant, const TopicSpec& spec, TypeSupport type) {
  participant_ = std::move(participant);
  spec_ = &spec;
  if (participant_->vendor() == Vendor::kCycloneDds) {
    if (auto ok = check_type(spec, type); !ok) return ok;
    auto entity = cyclone::ReaderEntity::create(*participant_->cyclone(), spec, type, this);
    if (!entity) return entity.error();
    cyclone_ = std::move(entity).value();
    return {};
  }
  auto topic = participant_->topic(spec, type);
  if (!topic) return topic.error();
  reader_ = participant_->subscriber()->create_datareader(*topic, reader_qos(spec.qos), this, StatusMask::all());
  if (reader_ == nullptr) return make_error(ErrorCode::kInternal, "cannot create a reader on " + std::string(spec.name));
  return {};
}

void ReaderBase::shutdown() {
  cyclone_.reset();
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

void ReaderBase::handle_matched(int current_count) {
  std::lock_guard lock(mutex_);
  matched_ = current_count;
  matched_changed_.notify_all();
}

void ReaderBase::handle_incompatible_qos(int policy_id, int total_count) {
  participant_->counters().incompatible_qos++;
  log::error("{}: a writer offers an incompatible QoS (policy id {}, {} times)", spec_->name, policy_id, total_count);
}

void ReaderBase::handle_deadline_missed(int total_count) {
  participant_->counters().deadline_missed++;
  if (total_count == 1 || total_count % 100 == 0) {
    log::warn("{}: no sample within the {} ms deadline ({} times)", spec_->name, spec_->qos.deadline_ms, total_count);
  }
}

void ReaderBase::handle_liveliness_changed(int alive_count, int not_alive_count) {
  std::function<void(int, int)> callback;
  {
    std::lock_guard lock(mutex_);
    callback = liveliness_callback_;
  }
  if (callback) callback(alive_count, not_alive_count);
}

void ReaderBase::handle_sample_lost(int total_count) {
  participant_->counters().samples_lost++;
  if (total_count == 1 || total_count % 100 == 0) log::debug("{}: {} samples lost", spec_->name, total_count);
}

void ReaderBase::on_data_available(DataReader* reader) {
  FastDdsSource source(reader);
  drain(source);
}

void ReaderBase::on_subscription_matched(DataReader*, const SubscriptionMatchedStatus& status) {
  handle_matched(status.current_count);
}

void ReaderBase::on_requested_incompatible_qos(DataReader*, const RequestedIncompatibleQosStatus& status) {
  handle_incompatible_qos(static_cast<int>(status.last_policy_id), status.total_count);
}

void ReaderBase::on_requested_deadline_missed(DataReader*, const RequestedDeadlineMissedStatus& status) {
  handle_deadline_missed(status.total_count);
}

void ReaderBase::on_liveliness_changed(DataReader*, const LivelinessChangedStatus& status) {
  handle_liveliness_changed(status.alive_count, status.not_alive_count);
}

void ReaderBase::on_sample_lost(DataReader*, const SampleLostStatus& status) { handle_sample_lost(status.total_count); }

}  // namespace nadine::dds
