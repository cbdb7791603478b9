#pragma once
// One DDS participant per process, loopback-only unless the caller exported a profile. Its vendor
// (Fast DDS or Cyclone DDS) is the process's: NADINE_DDS_VENDOR, else dds.vendor, else Fast DDS
// (nadine/dds/environment.h). Adapters are the only code that includes this header (it pulls in
// Fast DDS, whose generated types both vendors carry).
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "nadine/common/result.h"
#include "nadine/dds/environment.h"
#include "nadine/dds/topics.h"
#include "nadine/security/keystore.h"

namespace nadine::dds {

namespace cyclone {
class ParticipantEntity;
}  // namespace cyclone

// Counters of the events DDS reports only to listeners; logged as they happen.
struct DdsEventCounters {
  std::atomic<std::uint64_t> incompatible_qos{0};
  std::atomic<std::uint64_t> deadline_missed{0};
  std::atomic<std::uint64_t> samples_lost{0};
  std::atomic<std::uint64_t> liveliness_lost{0};
};

class Participant {
 public:
  // Secured when the process has a keystore (NADINE_KEYSTORE or dds.keystore, see
  // nadine/security/keystore.h), as its identity: run_service's service name, else NADINE_IDENTITY,
  // else `name`. Throws ConfigError when security is asked for and cannot be applied.
  static Result<std::shared_ptr<Participant>> create(int domain_id, const std::string& name);
  // Explicit security: `identity` set = secured as that identity, nullopt = plain (tests, benchmarks).
  static Result<std::shared_ptr<Participant>> create(int domain_id, const std::string& name,
                                                     const std::optional<security::IdentityFiles>& identity);
  // Explicit vendor too (interoperability tests and benchmarks put both in one process).
  static Result<std::shared_ptr<Participant>> create(int domain_id, const std::string& name,
                                                     const std::optional<security::IdentityFiles>& identity,
                                                     Vendor vendor);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  int domain_id() const { return domain_id_; }
  const std::string& name() const { return name_; }
  // The DDS Security identity ("" when the participant is not secured).
  const std::string& identity() const { return identity_; }
  Vendor vendor() const { return vendor_; }
  // The Fast DDS entities; nullptr on a Cyclone participant.
  eprosima::fastdds::dds::DomainParticipant* raw() { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() { return subscriber_; }
  DdsEventCounters& counters() { return counters_; }

  // The topic of `spec`, created once per participant with its type registered (Fast DDS).
  Result<eprosima::fastdds::dds::Topic*> topic(const TopicSpec& spec, eprosima::fastdds::dds::TypeSupport type);
  // The Cyclone side of a Cyclone participant; nullptr on a Fast DDS one.
  cyclone::ParticipantEntity* cyclone() { return cyclone_.get(); }

 private:
  Participant();
  int domain_id_ = 0;
  std::string name_;
  std::string identity_;
  Vendor vendor_ = Vendor::kFastDds;
  std::unique_ptr<cyclone::ParticipantEntity> cyclone_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*, std::less<>> topics_;
  DdsEventCounters counters_;
};

}  // namespace nadine::dds
