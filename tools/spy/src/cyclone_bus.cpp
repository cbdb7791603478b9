#include "nadine/spy/cyclone_bus.h"

#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsrt/endian.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <cstdlib>
#include <cstring>

#include "nadine/common/clock.h"
#include "nadine/common/config.h"
#include "nadine/dds/cyclone_security.h"
#include "nadine/spy/cyclone_security.h"
#include "nadine/spy/type_registry.h"

namespace nadine::spy {

namespace {
constexpr int kBatch = 32;

// A C sample of `type`, freed with its contents.
struct CSample {
  const TypeEntry* type;
  void* data;
  explicit CSample(const TypeEntry* t) : type(t), data(std::calloc(1, t->size)) {}
  ~CSample() {
    dds_sample_free(data, type->descriptor, DDS_FREE_CONTENTS);
    std::free(data);
  }
  CSample(const CSample&) = delete;
  CSample& operator=(const CSample&) = delete;
};

// Serialized bytes (encapsulation header first) into a C sample: the header names the byte order
// and XCDR version; the body is checked against the type's ops and swapped to native order.
Status decode_cdr(const TypeEntry& type, std::string_view cdr, CSample& out) {
  if (cdr.size() < 4) return make_error(ErrorCode::kMalformed, "a serialized sample needs a 4-byte encapsulation header");
  const unsigned id = (static_cast<unsigned char>(cdr[0]) << 8) | static_cast<unsigned char>(cdr[1]);
  std::uint32_t xcdr = 0;
  if (id == 0x0000 || id == 0x0001) xcdr = 1;       // CDR_BE, CDR_LE
  else if (id == 0x0006 || id == 0x0007) xcdr = 2;  // CDR2_BE, CDR2_LE
  else return make_error(ErrorCode::kMalformed, "unsupported encapsulation id " + std::to_string(id));
  const bool little = (id & 1) != 0;
  const bool host_little = DDSRT_ENDIAN == DDSRT_LITTLE_ENDIAN;
  std::string body(cdr.substr(4));
  std::uint32_t off = 0;
  if (dds_stream_normalize_data(body.data(), &off, static_cast<std::uint32_t>(body.size()), little != host_little, xcdr,
                                type.descriptor->m_ops) == nullptr)
    return make_error(ErrorCode::kMalformed, std::string("the bytes are not a valid ") + type.type_name);
  dds_istream_t is;
  dds_istream_init(&is, static_cast<std::uint32_t>(body.size()), body.data(), xcdr);
  dds_stream_read(&is, static_cast<char*>(out.data), type.descriptor->m_ops);
  dds_istream_fini(&is);
  return {};
}

const TypeEntry* type_of_topic(const std::string& topic) {
  const dds::TopicSpec* spec = dds::find_topic(topic);
  return spec == nullptr ? nullptr : find_type(std::string(spec->type_name));
}

}  // namespace

Result<nlohmann::json> cdr_to_json(const std::string& topic, std::string_view cdr) {
  const TypeEntry* type = type_of_topic(topic);
  if (type == nullptr) return make_error(ErrorCode::kNotFound, "unknown topic " + topic);
  CSample sample(type);
  if (auto s = decode_cdr(*type, cdr, sample); !s) return make_error(s.error().code, topic + ": " + s.error().message);
  return type->to_json(sample.data);
}

dds_qos_t* make_cyclone_qos(const dds::QosSpec& spec, bool writer) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, spec.reliability == dds::Reliability::kReliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_durability(q, spec.durability == dds::Durability::kTransientLocal ? DDS_DURABILITY_TRANSIENT_LOCAL
                                                                              : DDS_DURABILITY_VOLATILE);
  // Readers keep more than the table's depth: the spy must not lose a burst while printing.
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, writer ? spec.history_depth : std::max(spec.history_depth, 1000));
  if (writer) {
    // Cyclone keeps transient-local history for late joiners by the durability-service history
    // (default: the last sample only), not by the writer's history: give it the table's depth.
    if (spec.durability == dds::Durability::kTransientLocal) {
      dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, spec.history_depth, DDS_LENGTH_UNLIMITED,
                                  DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
    }
    if (spec.deadline_ms > 0) dds_qset_deadline(q, DDS_MSECS(spec.deadline_ms));
    if (spec.lifespan_ms > 0) dds_qset_lifespan(q, DDS_MSECS(spec.lifespan_ms));
    if (spec.lease_ms > 0) {
      dds_qset_liveliness(q, spec.liveliness == dds::Liveliness::kManualByTopic ? DDS_LIVELINESS_MANUAL_BY_TOPIC
                                                                                : DDS_LIVELINESS_AUTOMATIC,
                          DDS_MSECS(spec.lease_ms));
    }
  }
  return q;
}

Result<std::unique_ptr<CycloneBus>> CycloneBus::create(int domain_id) {
  std::unique_ptr<CycloneBus> self(new CycloneBus());
  // With a keystore the spy joins as its identity (read-only nadine-spy unless NADINE_IDENTITY).
  const auto identity = spy_identity();
  dds_qos_t* qos = identity ? dds::cyclone_security_qos(*identity) : nullptr;
  self->participant_ = dds_create_participant(static_cast<dds_domainid_t>(domain_id), qos, nullptr);
  if (qos) dds_delete_qos(qos);
  if (self->participant_ < 0 && identity) {
    throw ConfigError(security::keystore_setting()->key + "=" + identity->keystore.string() +
                      ": Cyclone refused the security files of identity '" + identity->name +
                      "': " + dds_strretcode(self->participant_) + " (nadine security check " +
                      identity->keystore.string() + ")");
  }
  if (self->participant_ < 0) {
    return make_error(ErrorCode::kUnavailable, std::string("cannot create a Cyclone participant: ") +
                                                   dds_strretcode(self->participant_));
  }
  self->waitset_ = dds_create_waitset(self->participant_);
  self->stop_guard_ = dds_create_guardcondition(self->participant_);
  dds_waitset_attach(self->waitset_, self->stop_guard_, 0);
  self->thread_ = std::thread([raw = self.get()] { raw->read_loop(); });
  return self;
}

CycloneBus::~CycloneBus() {
  running_.store(false);
  if (stop_guard_ > 0) dds_set_guardcondition(stop_guard_, true);
  if (thread_.joinable()) thread_.join();
  if (participant_ > 0) dds_delete(participant_);
}

Result<dds_entity_t> CycloneBus::topic_entity(const dds::TopicSpec& spec) {
  const std::string name(spec.name);
  auto found = topics_.find(name);
  if (found != topics_.end()) return found->second;
  const TypeEntry* type = find_type(std::string(spec.type_name));
  if (type == nullptr) return make_error(ErrorCode::kNotFound, "no Cyclone type for " + std::string(spec.type_name));
  const dds_entity_t topic = dds_create_topic(participant_, type->descriptor, name.c_str(), nullptr, nullptr);
  if (topic < 0) return make_error(ErrorCode::kInternal, "cannot create topic " + name + ": " + dds_strretcode(topic));
  topics_[name] = topic;
  return topic;
}

Status CycloneBus::subscribe(const std::string& topic, std::function<void(const ReceivedSample&)> on_sample,
                             Delivery delivery) {
  const dds::TopicSpec* spec = dds::find_topic(topic);
  if (spec == nullptr) return make_error(ErrorCode::kNotFound, "unknown topic " + topic + " (see: nadine spy list)");
  std::lock_guard lock(mutex_);
  auto entity = topic_entity(*spec);
  if (!entity) return entity.error();
  dds_qos_t* qos = make_cyclone_qos(spec->qos, false);
  const dds_entity_t reader = dds_create_reader(participant_, *entity, qos, nullptr);
  dds_delete_qos(qos);
  if (reader < 0) return make_error(ErrorCode::kInternal, "cannot create a reader on " + topic + ": " + dds_strretcode(reader));
  const dds_entity_t condition = dds_create_readcondition(reader, DDS_ANY_STATE);
  readers_[reader] = Reader{topic, reader, find_type(std::string(spec->type_name)), std::move(on_sample), delivery};
  dds_waitset_attach(waitset_, condition, static_cast<dds_attach_t>(reader));
  return {};
}

void CycloneBus::read_loop() {
  dds_attach_t triggered[64];
  while (running_.load()) {
    const dds_return_t n = dds_waitset_wait(waitset_, triggered, 64, DDS_MSECS(200));
    if (!running_.load()) break;
    for (dds_return_t i = 0; i < n; ++i) {
      const auto reader = static_cast<dds_entity_t>(triggered[i]);
      if (reader != 0) take_all(reader);
    }
  }
}

void CycloneBus::stop_reading() {
  if (!running_.exchange(false)) return;
  if (stop_guard_ > 0) dds_set_guardcondition(stop_guard_, true);
  if (thread_.joinable()) thread_.join();
  std::vector<dds_entity_t> readers;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [entity, r] : readers_) readers.push_back(entity);
  }
  for (const auto reader : readers) take_all(reader);
}

void CycloneBus::take_all(dds_entity_t reader) {
  Reader* r = nullptr;
  {
    std::lock_guard lock(mutex_);
    auto found = readers_.find(reader);
    if (found != readers_.end()) r = &found->second;
  }
  if (r == nullptr) return;
  const auto* type = static_cast<const TypeEntry*>(r->type);
  for (;;) {
    // Taken serialized: the bytes as they came off the wire, converted to JSON only if asked.
    ddsi_serdata* samples[kBatch] = {nullptr};
    dds_sample_info_t infos[kBatch];
    const dds_return_t got = dds_takecdr(reader, samples, kBatch, infos, DDS_ANY_STATE);
    for (dds_return_t k = 0; k < got; ++k) {
      if (infos[k].valid_data) {
        ReceivedSample s;
        s.topic = r->topic;
        s.received_ns = SystemClock::instance().now();
        s.received_unix_ns = wall_clock_now();
        s.source_ns = infos[k].source_timestamp;
        if (r->delivery != Delivery::kJson) {
          s.cdr.resize(ddsi_serdata_size(samples[k]));
          ddsi_serdata_to_ser(samples[k], 0, s.cdr.size(), s.cdr.data());
        }
        if (r->delivery != Delivery::kCdr) {
          CSample c(type);
          if (ddsi_serdata_to_sample(samples[k], c.data, nullptr, nullptr)) s.sample = type->to_json(c.data);
        }
        r->callback(s);
      }
      ddsi_serdata_unref(samples[k]);
    }
    if (got < kBatch) break;
  }
}

Result<dds_entity_t> CycloneBus::writer_for(const std::string& topic) {
  const dds::TopicSpec* spec = dds::find_topic(topic);
  if (spec == nullptr) return make_error(ErrorCode::kNotFound, "unknown topic " + topic);
  std::lock_guard lock(mutex_);
  auto found = writers_.find(topic);
  if (found != writers_.end()) return found->second;
  auto entity = topic_entity(*spec);
  if (!entity) return entity.error();
  dds_qos_t* qos = make_cyclone_qos(spec->qos, true);
  const dds_entity_t writer = dds_create_writer(participant_, *entity, qos, nullptr);
  dds_delete_qos(qos);
  if (writer < 0) return make_error(ErrorCode::kInternal, "cannot create a writer on " + topic);
  writers_[topic] = writer;
  return writer;
}

Status CycloneBus::prepare_writer(const std::string& topic) {
  auto w = writer_for(topic);
  if (!w) return w.error();
  return {};
}

Status CycloneBus::publish(const std::string& topic, const nlohmann::json& sample) {
  auto w = writer_for(topic);
  if (!w) return w.error();
  const dds_entity_t writer = *w;
  const TypeEntry* type = find_type(std::string(dds::find_topic(topic)->type_name));
  void* buffer = std::calloc(1, type->size);
  try {
    type->from_json(sample, buffer);
  } catch (const std::exception& e) {
    dds_sample_free(buffer, type->descriptor, DDS_FREE_CONTENTS);
    std::free(buffer);
    return make_error(ErrorCode::kMalformed, topic + ": the sample does not fit " + type->type_name + ": " + e.what());
  }
  const dds_return_t rc = dds_write(writer, buffer);
  dds_sample_free(buffer, type->descriptor, DDS_FREE_CONTENTS);
  std::free(buffer);
  if (rc != DDS_RETCODE_OK) return make_error(ErrorCode::kUnavailable, topic + ": write failed: " + dds_strretcode(rc));
  return {};
}

Status CycloneBus::publish_cdr(const std::string& topic, std::string_view cdr) {
  auto w = writer_for(topic);
  if (!w) return w.error();
  const TypeEntry* type = type_of_topic(topic);
  CSample sample(type);
  if (auto s = decode_cdr(*type, cdr, sample); !s) return make_error(s.error().code, topic + ": " + s.error().message);
  const dds_return_t rc = dds_write(*w, sample.data);
  if (rc != DDS_RETCODE_OK) return make_error(ErrorCode::kUnavailable, topic + ": write failed: " + dds_strretcode(rc));
  return {};
}

bool CycloneBus::wait_for_acks(const std::string& topic, std::chrono::milliseconds timeout) {
  dds_entity_t writer = 0;
  {
    std::lock_guard lock(mutex_);
    auto found = writers_.find(topic);
    if (found == writers_.end()) return true;
    writer = found->second;
  }
  return dds_wait_for_acks(writer, DDS_MSECS(timeout.count())) == DDS_RETCODE_OK;
}

bool CycloneBus::wait_for_readers(const std::string& topic, int count, std::chrono::milliseconds timeout) {
  dds_entity_t writer = 0;
  {
    std::lock_guard lock(mutex_);
    auto found = writers_.find(topic);
    if (found == writers_.end()) return false;
    writer = found->second;
  }
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    dds_publication_matched_status_t st;
    if (dds_get_publication_matched_status(writer, &st) == DDS_RETCODE_OK && static_cast<int>(st.current_count) >= count)
      return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

bool CycloneBus::wait_for_writers(const std::string& topic, int count, std::chrono::milliseconds timeout) {
  std::vector<dds_entity_t> readers;
  {
    std::lock_guard lock(mutex_);
    for (auto& [entity, r] : readers_) {
      if (r.topic == topic) readers.push_back(entity);
    }
  }
  if (readers.empty()) return false;
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    dds_subscription_matched_status_t st;
    if (dds_get_subscription_matched_status(readers.front(), &st) == DDS_RETCODE_OK &&
        static_cast<int>(st.current_count) >= count)
      return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

std::vector<DiscoveredEndpoint> CycloneBus::discover(std::chrono::milliseconds wait) {
  std::vector<DiscoveredEndpoint> found;
  const dds_entity_t pubs = dds_create_reader(participant_, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  const dds_entity_t subs = dds_create_reader(participant_, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
  std::this_thread::sleep_for(wait);  // discovery has no "done" event: collect for a while
  for (const auto& [reader, is_writer] : {std::pair{pubs, true}, std::pair{subs, false}}) {
    void* samples[256] = {nullptr};
    dds_sample_info_t infos[256];
    const dds_return_t n = dds_read(reader, samples, infos, 256, 256);
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      found.push_back({e->topic_name ? e->topic_name : "", e->type_name ? e->type_name : "", is_writer});
    }
    if (n > 0) dds_return_loan(reader, samples, n);
    dds_delete(reader);
  }
  return found;
}

}  // namespace nadine::spy
