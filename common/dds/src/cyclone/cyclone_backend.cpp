#include "nadine/dds/endpoint.h"

#include <algorithm>

#include "nadine/common/config.h"
#include "nadine/common/log.h"
// Cyclone last: its headers define PID_* macros that break Fast DDS's enums.
#include "cyclone_backend.h"

#include "nadine/dds/cyclone_security.h"
#include "fastcdr_sertype.h"

namespace nadine::dds::cyclone {

namespace {

constexpr std::int32_t kMaxInstances = 100000;  // as the Fast DDS side (qos.cpp)

// Writer and reader QoS alike, the same policies qos.cpp sets for Fast DDS.
dds_qos_t* common_qos(const QosSpec& spec) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, spec.reliability == Reliability::kReliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_durability(q, spec.durability == Durability::kTransientLocal ? DDS_DURABILITY_TRANSIENT_LOCAL
                                                                         : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, spec.history_depth);
  dds_qset_resource_limits(q, DDS_LENGTH_UNLIMITED, kMaxInstances, spec.history_depth);
  if (spec.deadline_ms > 0) dds_qset_deadline(q, DDS_MSECS(spec.deadline_ms));
  dds_qset_liveliness(q, spec.liveliness == Liveliness::kManualByTopic ? DDS_LIVELINESS_MANUAL_BY_TOPIC : DDS_LIVELINESS_AUTOMATIC,
                      spec.lease_ms > 0 ? DDS_MSECS(spec.lease_ms) : DDS_INFINITY);
  // The bytes are fastddsgen's XCDR1, whatever Cyclone would pick for a type of its own.
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  return q;
}

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

struct ListenerDeleter {
  void operator()(dds_listener_t* l) const { dds_delete_listener(l); }
};
using ListenerPtr = std::unique_ptr<dds_listener_t, ListenerDeleter>;

std::string retcode(dds_return_t rc) { return dds_strretcode(rc); }

}  // namespace

dds_qos_t* writer_qos(const QosSpec& spec) {
  dds_qos_t* q = common_qos(spec);
  // Cyclone serves late joiners from the durability-service history (default: the last sample
  // only), not from the writer's history: give it the table's depth.
  if (spec.durability == Durability::kTransientLocal) {
    dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, spec.history_depth, DDS_LENGTH_UNLIMITED, kMaxInstances,
                                spec.history_depth);
  }
  if (spec.lifespan_ms > 0) dds_qset_lifespan(q, DDS_MSECS(spec.lifespan_ms));
  return q;
}

dds_qos_t* reader_qos(const QosSpec& spec) { return common_qos(spec); }


// ------------------------------------------------------------------------------------ participant

Result<std::unique_ptr<ParticipantEntity>> ParticipantEntity::create(
    int domain_id, const std::string& name, const std::optional<security::IdentityFiles>& identity) {
  std::unique_ptr<ParticipantEntity> self(new ParticipantEntity());
  QosPtr qos(identity ? cyclone_security_qos(*identity) : dds_create_qos());
  dds_qset_entity_name(qos.get(), name.c_str());
  self->participant_ = dds_create_participant(static_cast<dds_domainid_t>(domain_id), qos.get(), nullptr);
  if (self->participant_ < 0) {
    const dds_return_t rc = self->participant_;
    self->participant_ = 0;
    if (identity) {
      // Asked-for security is never dropped: the plugins refused the files.
      throw ConfigError(std::string(security::keystore_setting() ? security::keystore_setting()->key : "keystore") +
                        "=" + identity->keystore.string() + ": Cyclone DDS refused the security files of identity '" +
                        identity->name + "': " + retcode(rc) + " (check them with: nadine security check " +
                        identity->keystore.string() + ")");
    }
    return make_error(ErrorCode::kUnavailable,
                      "cannot create a Cyclone DDS participant on domain " + std::to_string(domain_id) + ": " + retcode(rc));
  }
  return self;
}

ParticipantEntity::~ParticipantEntity() {
  if (participant_ > 0) dds_delete(participant_);
}

Result<dds_entity_t> ParticipantEntity::topic(const TopicSpec& spec, const eprosima::fastdds::dds::TypeSupport& type) {
  std::lock_guard lock(mutex_);
  const auto found = topics_.find(spec.name);
  if (found != topics_.end()) return found->second;
  ddsi_sertype* sertype = make_sertype(type);
  const std::string name(spec.name);
  const dds_entity_t topic = dds_create_topic_sertype(participant_, name.c_str(), &sertype, nullptr, nullptr, nullptr);
  if (topic < 0) {
    ddsi_sertype_unref(sertype);  // still ours when the topic was refused
    return make_error(ErrorCode::kInternal, "cannot create Cyclone topic " + name + ": " + retcode(topic));
  }
  topics_.emplace(name, topic);
  return topic;
}

// ------------------------------------------------------------------------------------ writer

Result<std::unique_ptr<WriterEntity>> WriterEntity::create(ParticipantEntity& participant, const TopicSpec& spec,
                                                           const eprosima::fastdds::dds::TypeSupport& type,
                                                           WriterBase* owner) {
  auto topic = participant.topic(spec, type);
  if (!topic) return topic.error();
  std::unique_ptr<WriterEntity> self(new WriterEntity(owner));
  ListenerPtr listener(dds_create_listener(self.get()));
  dds_lset_publication_matched(listener.get(), &WriterEntity::on_publication_matched);
  dds_lset_offered_incompatible_qos(listener.get(), &WriterEntity::on_offered_incompatible_qos);
  dds_lset_offered_deadline_missed(listener.get(), &WriterEntity::on_offered_deadline_missed);
  dds_lset_liveliness_lost(listener.get(), &WriterEntity::on_liveliness_lost);
  QosPtr qos(writer_qos(spec.qos));
  self->writer_ = dds_create_writer(participant.handle(), *topic, qos.get(), listener.get());
  if (self->writer_ < 0) {
    const dds_return_t rc = self->writer_;
    self->writer_ = 0;
    // Under DDS Security a writer the permissions do not grant is refused here.
    return make_error(ErrorCode::kInternal, "cannot create a writer on " + std::string(spec.name) + ": " + retcode(rc));
  }
  return self;
}

WriterEntity::~WriterEntity() {
  if (writer_ > 0) {
    dds_set_listener(writer_, nullptr);  // returns once no callback runs
    dds_delete(writer_);
  }
}

bool WriterEntity::write(const void* sample) {
  const dds_return_t rc = dds_write(writer_, sample);
  if (rc == DDS_RETCODE_OK) return true;
  log::warn("DDS write failed: {}", retcode(rc));
  return false;
}

bool WriterEntity::dispose(const void* sample) { return dds_dispose(writer_, sample) == DDS_RETCODE_OK; }

bool WriterEntity::wait_for_acknowledgments(std::chrono::milliseconds timeout) {
  return dds_wait_for_acks(writer_, DDS_MSECS(timeout.count())) == DDS_RETCODE_OK;
}

void WriterEntity::assert_liveliness() { dds_assert_liveliness(writer_); }

void WriterEntity::on_publication_matched(dds_entity_t, const dds_publication_matched_status_t status, void* arg) {
  static_cast<WriterEntity*>(arg)->owner_->handle_matched(static_cast<int>(status.current_count));
}

void WriterEntity::on_offered_incompatible_qos(dds_entity_t, const dds_offered_incompatible_qos_status_t status,
                                               void* arg) {
  static_cast<WriterEntity*>(arg)->owner_->handle_incompatible_qos(static_cast<int>(status.last_policy_id),
                                                                   static_cast<int>(status.total_count));
}

void WriterEntity::on_offered_deadline_missed(dds_entity_t, const dds_offered_deadline_missed_status_t status,
                                              void* arg) {
  static_cast<WriterEntity*>(arg)->owner_->handle_deadline_missed(static_cast<int>(status.total_count));
}

void WriterEntity::on_liveliness_lost(dds_entity_t, const dds_liveliness_lost_status_t status, void* arg) {
  static_cast<WriterEntity*>(arg)->owner_->handle_liveliness_lost(static_cast<int>(status.total_count));
}

// ------------------------------------------------------------------------------------ reader

namespace {
// One sample per take, into the wrapper's T (Cyclone deserializes it through the sertype).
class CycloneSource final : public SampleSource {
 public:
  explicit CycloneSource(dds_entity_t reader) : reader_(reader) {}
  Taken take_next(void* sample) override {
    void* samples[1] = {sample};
    dds_sample_info_t info;
    const dds_return_t n = dds_take(reader_, samples, &info, 1, 1);
    if (n <= 0) return Taken::kNone;
    return info.valid_data ? Taken::kValid : Taken::kInvalid;
  }

 private:
  dds_entity_t reader_;
};
}  // namespace

Result<std::unique_ptr<ReaderEntity>> ReaderEntity::create(ParticipantEntity& participant, const TopicSpec& spec,
                                                           const eprosima::fastdds::dds::TypeSupport& type,
                                                           ReaderBase* owner) {
  auto topic = participant.topic(spec, type);
  if (!topic) return topic.error();
  std::unique_ptr<ReaderEntity> self(new ReaderEntity(owner));
  ListenerPtr listener(dds_create_listener(self.get()));
  dds_lset_data_available(listener.get(), &ReaderEntity::on_data_available);
  dds_lset_subscription_matched(listener.get(), &ReaderEntity::on_subscription_matched);
  dds_lset_requested_incompatible_qos(listener.get(), &ReaderEntity::on_requested_incompatible_qos);
  dds_lset_requested_deadline_missed(listener.get(), &ReaderEntity::on_requested_deadline_missed);
  dds_lset_liveliness_changed(listener.get(), &ReaderEntity::on_liveliness_changed);
  dds_lset_sample_lost(listener.get(), &ReaderEntity::on_sample_lost);
  QosPtr qos(reader_qos(spec.qos));
  self->reader_ = dds_create_reader(participant.handle(), *topic, qos.get(), listener.get());
  if (self->reader_ < 0) {
    const dds_return_t rc = self->reader_;
    self->reader_ = 0;
    return make_error(ErrorCode::kInternal, "cannot create a reader on " + std::string(spec.name) + ": " + retcode(rc));
  }
  // Samples that arrived before the listener could see them (transient-local history) are waiting.
  CycloneSource source(self->reader_);
  owner->drain(source);
  return self;
}

ReaderEntity::~ReaderEntity() {
  if (reader_ > 0) {
    dds_set_listener(reader_, nullptr);
    dds_delete(reader_);
  }
}

void ReaderEntity::on_data_available(dds_entity_t reader, void* arg) {
  CycloneSource source(reader);
  static_cast<ReaderEntity*>(arg)->owner_->drain(source);
}

void ReaderEntity::on_subscription_matched(dds_entity_t, const dds_subscription_matched_status_t status, void* arg) {
  static_cast<ReaderEntity*>(arg)->owner_->handle_matched(static_cast<int>(status.current_count));
}

void ReaderEntity::on_requested_incompatible_qos(dds_entity_t, const dds_requested_incompatible_qos_status_t status,
                                                 void* arg) {
  static_cast<ReaderEntity*>(arg)->owner_->handle_incompatible_qos(static_cast<int>(status.last_policy_id),
                                                                   static_cast<int>(status.total_count));
}

void ReaderEntity::on_requested_deadline_missed(dds_entity_t, const dds_requested_deadline_missed_status_t status,
                                                void* arg) {
  static_cast<ReaderEntity*>(arg)->owner_->handle_deadline_missed(static_cast<int>(status.total_count));
}

void ReaderEntity::on_liveliness_changed(dds_entity_t, const dds_liveliness_changed_status_t status, void* arg) {
  static_cast<ReaderEntity*>(arg)->owner_->handle_liveliness_changed(static_cast<int>(status.alive_count),
                                                                     static_cast<int>(status.not_alive_count));
}

void ReaderEntity::on_sample_lost(dds_entity_t, const dds_sample_lost_status_t status, void* arg) {
  static_cast<ReaderEntity*>(arg)->owner_->handle_sample_lost(static_cast<int>(status.total_count));
}

}  // namespace nadine::dds::cyclone
