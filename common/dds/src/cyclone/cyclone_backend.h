#pragma once
// The Cyclone DDS side of nadine::dds: a participant, writers and readers over the fastddsgen types
// (fastcdr_sertype.h). WriterBase and ReaderBase own one of these when their participant's vendor
// is Cyclone; the listeners report to them exactly as the Fast DDS listeners do.
// Fast DDS first: Cyclone's headers define PID_* macros that break Fast DDS's enums.
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <dds/dds.h>

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "nadine/common/result.h"
#include "nadine/dds/topics.h"
#include "nadine/security/keystore.h"

namespace nadine::dds {
class WriterBase;
class ReaderBase;
}  // namespace nadine::dds

namespace nadine::dds::cyclone {

// QoS of a topic from the table, as the Fast DDS side sets it (qos.cpp), in Cyclone's terms.
dds_qos_t* writer_qos(const QosSpec& spec);
dds_qos_t* reader_qos(const QosSpec& spec);

class ParticipantEntity {
 public:
  // Throws ConfigError when `identity` is set and Cyclone refuses its files: no plaintext fallback.
  static Result<std::unique_ptr<ParticipantEntity>> create(int domain_id, const std::string& name,
                                                           const std::optional<security::IdentityFiles>& identity);
  ~ParticipantEntity();
  ParticipantEntity(const ParticipantEntity&) = delete;
  ParticipantEntity& operator=(const ParticipantEntity&) = delete;

  dds_entity_t handle() const { return participant_; }
  // The topic of `spec`, created once with the type's sertype.
  Result<dds_entity_t> topic(const TopicSpec& spec, const eprosima::fastdds::dds::TypeSupport& type);

 private:
  ParticipantEntity() = default;
  dds_entity_t participant_ = 0;
  std::mutex mutex_;
  std::map<std::string, dds_entity_t, std::less<>> topics_;
};

class WriterEntity {
 public:
  static Result<std::unique_ptr<WriterEntity>> create(ParticipantEntity& participant, const TopicSpec& spec,
                                                      const eprosima::fastdds::dds::TypeSupport& type,
                                                      WriterBase* owner);
  ~WriterEntity();
  WriterEntity(const WriterEntity&) = delete;
  WriterEntity& operator=(const WriterEntity&) = delete;

  bool write(const void* sample);
  bool dispose(const void* sample);
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout);
  void assert_liveliness();

 private:
  explicit WriterEntity(WriterBase* owner) : owner_(owner) {}
  static void on_publication_matched(dds_entity_t, const dds_publication_matched_status_t status, void* arg);
  static void on_offered_incompatible_qos(dds_entity_t, const dds_offered_incompatible_qos_status_t status, void* arg);
  static void on_offered_deadline_missed(dds_entity_t, const dds_offered_deadline_missed_status_t status, void* arg);
  static void on_liveliness_lost(dds_entity_t, const dds_liveliness_lost_status_t status, void* arg);

  WriterBase* owner_;
  dds_entity_t writer_ = 0;
};

class ReaderEntity {
 public:
  static Result<std::unique_ptr<ReaderEntity>> create(ParticipantEntity& participant, const TopicSpec& spec,
                                                      const eprosima::fastdds::dds::TypeSupport& type,
                                                      ReaderBase* owner);
  // Detaches the listener (waiting for a callback in progress) and deletes the reader.
  ~ReaderEntity();
  ReaderEntity(const ReaderEntity&) = delete;
  ReaderEntity& operator=(const ReaderEntity&) = delete;

 private:
  explicit ReaderEntity(ReaderBase* owner) : owner_(owner) {}
  static void on_data_available(dds_entity_t reader, void* arg);
  static void on_subscription_matched(dds_entity_t, const dds_subscription_matched_status_t status, void* arg);
  static void on_requested_incompatible_qos(dds_entity_t, const dds_requested_incompatible_qos_status_t status,
                                            void* arg);
  static void on_requested_deadline_missed(dds_entity_t, const dds_requested_deadline_missed_status_t status,
                                           void* arg);
  static void on_liveliness_changed(dds_entity_t, const dds_liveliness_changed_status_t status, void* arg);
  static void on_sample_lost(dds_entity_t, const dds_sample_lost_status_t status, void* arg);

  ReaderBase* owner_;
  dds_entity_t reader_ = 0;
};

}  // namespace nadine::dds::cyclone
