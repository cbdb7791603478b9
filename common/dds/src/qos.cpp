#include "nadine/dds/qos.h"

namespace nadine::dds {

using namespace eprosima::fastdds::dds;

namespace {

eprosima::fastrtps::Duration_t duration_ms(std::int64_t ms) {
  return eprosima::fastrtps::Duration_t(static_cast<int32_t>(ms / 1000), static_cast<uint32_t>((ms % 1000) * 1000000));
}

constexpr int32_t kMaxInstances = 100000;

template <class Q>
void apply(const QosSpec& spec, Q& q) {
  q.reliability().kind = spec.reliability == Reliability::kReliable ? RELIABLE_RELIABILITY_QOS : BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = spec.durability == Durability::kTransientLocal ? TRANSIENT_LOCAL_DURABILITY_QOS : VOLATILE_DURABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = spec.history_depth;
  // Fast DDS 2.9's resource defaults hold at most 10 instances: an 11th key was refused (the
  // writer's write() failed, a reader dropped it without a word), so `nadine status` listed 10 of
  // the 11 services and an 11th person's user_state never left vision. Instances are bounded by
  // what the keys name (services, people, cameras, microphones). The writer's pool maximum is
  // depth x max_instances, so this must be a number, not LENGTH_UNLIMITED; it is a ceiling, not a
  // preallocation.
  q.resource_limits().max_instances = kMaxInstances;
  q.resource_limits().max_samples_per_instance = spec.history_depth;
  q.resource_limits().max_samples = LENGTH_UNLIMITED;
  if (spec.deadline_ms > 0) q.deadline().period = duration_ms(spec.deadline_ms);
  if (spec.lifespan_ms > 0) q.lifespan().duration = duration_ms(spec.lifespan_ms);
  q.liveliness().kind = spec.liveliness == Liveliness::kManualByTopic ? MANUAL_BY_TOPIC_LIVELINESS_QOS
                                                                      : AUTOMATIC_LIVELINESS_QOS;
  if (spec.lease_ms > 0) {
    q.liveliness().lease_duration = duration_ms(spec.lease_ms);
    // Assert at a third of the lease so one late announcement does not flap the liveliness.
    q.liveliness().announcement_period = duration_ms(spec.lease_ms / 3);
  }
}

}  // namespace

DataWriterQos writer_qos(const QosSpec& spec) {
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  apply(spec, q);
  // Synchronous publishing (the vendor default): write() sends on the caller's thread. Fast DDS 2.9
  // fragments large samples in this mode too, and the asynchronous thread hop measured 150-250 us
  // per round trip on loopback (docs/performance.md, DDS).
  q.publish_mode().kind = SYNCHRONOUS_PUBLISH_MODE;
  return q;
}

DataReaderQos reader_qos(const QosSpec& spec) {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  apply(spec, q);
  return q;
}

}  // namespace nadine::dds
