#include "nadine/dds/participant.h"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include <cstdlib>

#include "nadine/common/config.h"
#include "nadine/common/log.h"
// Cyclone last: its headers define PID_* macros that break Fast DDS's enums.
#include "cyclone/cyclone_backend.h"


namespace nadine::dds {

using namespace eprosima::fastdds::dds;

namespace {

// The OMG DDS Security built-in plugins of Fast DDS 2.9 (PKI-DH, Access-Permissions, AES-GCM-GMAC)
// with the identity's keystore files.
void add_security_properties(DomainParticipantQos& qos, const security::IdentityFiles& id) {
  auto& p = qos.properties().properties();
  auto set = [&](const std::string& name, const std::string& value) {
    for (auto& existing : p) {
      if (existing.name() == name) {
        existing.value(value);
        return;
      }
    }
    p.emplace_back(name, value);
  };
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", security::file_uri(id.identity_ca));
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", security::file_uri(id.certificate));
  set("dds.sec.auth.builtin.PKI-DH.private_key", security::file_uri(id.private_key));
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", security::file_uri(id.permissions_ca));
  set("dds.sec.access.builtin.Access-Permissions.governance", security::file_uri(id.governance));
  set("dds.sec.access.builtin.Access-Permissions.permissions", security::file_uri(id.permissions));
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

// Fast DDS 2.9 (Debian 12) cannot secure discovery-server mode: a secured client of a server
// asserts in SecurityManager::encode_rtps_message, and secure discovery servers arrived in Fast DDS
// 2.10 ("Enabled secure communications on Discovery Server"). Refused with the settings to change,
// instead of a crash or a silently unsecured mesh.
void refuse_unsecurable_discovery(const DomainParticipantQos& qos) {
  using eprosima::fastrtps::rtps::DiscoveryProtocol_t;
  const auto protocol = qos.wire_protocol().builtin.discovery_config.discoveryProtocol;
  if (protocol == DiscoveryProtocol_t::SIMPLE) return;
  const auto setting = security::keystore_setting();
  const char* profile = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  throw ConfigError(std::string(setting ? setting->key : "keystore") +
                    ": DDS Security cannot be used with Fast DDS discovery-server mode (FASTRTPS_DEFAULT_PROFILES_FILE=" +
                    (profile ? profile : "?") +
                    "): Fast DDS 2.9 has no secure discovery server (it came with 2.10). Use the LAN profile "
                    "deploy/dds/fastdds_lan.xml, whose unicast discovery needs no multicast either");
}

}  // namespace

Result<std::shared_ptr<Participant>> Participant::create(int domain_id, const std::string& name) {
  return create(domain_id, name, security::active_identity(name, /*for_dds=*/true));
}

Result<std::shared_ptr<Participant>> Participant::create(int domain_id, const std::string& name,
                                                         const std::optional<security::IdentityFiles>& identity) {
  return create(domain_id, name, identity, process_vendor());
}

Result<std::shared_ptr<Participant>> Participant::create(int domain_id, const std::string& name,
                                                         const std::optional<security::IdentityFiles>& identity,
                                                         Vendor vendor) {
  use_loopback_profiles_by_default();
  if (vendor == Vendor::kCycloneDds) {
    auto entity = cyclone::ParticipantEntity::create(domain_id, name, identity);  // throws when security fails
    if (!entity) return entity.error();
    std::shared_ptr<Participant> self(new Participant());
    self->domain_id_ = domain_id;
    self->name_ = name;
    self->identity_ = identity ? identity->name : "";
    self->vendor_ = Vendor::kCycloneDds;
    self->cyclone_ = std::move(entity).value();
    if (identity) log::info("DDS Security on (Cyclone DDS): identity '{}' from {}", identity->name, identity->keystore.string());
    return self;
  }
  auto* factory = DomainParticipantFactory::get_instance();
  // load_profiles() before reading the default QoS, or the XML profile is ignored (toolchain P8).
  factory->load_profiles();
  DomainParticipantQos qos;
  factory->get_default_participant_qos(qos);
  qos.name(name);
  if (identity) {
    refuse_unsecurable_discovery(qos);
    add_security_properties(qos, *identity);
  }
  std::shared_ptr<Participant> self(new Participant());
  self->domain_id_ = domain_id;
  self->name_ = name;
  self->identity_ = identity ? identity->name : "";
  self->participant_ = factory->create_participant(domain_id, qos);
  if (self->participant_ == nullptr) {
    if (identity) {
      // Asked-for security is never dropped: the plugins refused the files (expired or foreign
      // certificate, a permissions document not signed by the permissions CA, a subject mismatch).
      throw ConfigError(std::string(security::keystore_setting() ? security::keystore_setting()->key : "keystore") +
                        "=" + identity->keystore.string() + ": Fast DDS refused the security files of identity '" +
                        identity->name + "' (see its log above; check them with: nadine security check " +
                        identity->keystore.string() + ")");
    }
    return make_error(ErrorCode::kUnavailable, "cannot create a DDS participant on domain " + std::to_string(domain_id));
  }
  if (identity) log::info("DDS Security on: identity '{}' from {}", identity->name, identity->keystore.string());
  self->publisher_ = self->participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
  self->subscriber_ = self->participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  if (!self->publisher_ || !self->subscriber_) {
    return make_error(ErrorCode::kUnavailable, "cannot create the DDS publisher/subscriber");
  }
  return self;
}

Participant::Participant() = default;

Participant::~Participant() {
  cyclone_.reset();
  if (participant_ == nullptr) return;
  participant_->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

Result<Topic*> Participant::topic(const TopicSpec& spec, TypeSupport type) {
  // The type is checked before the cache, so a second endpoint of the wrong type is refused too.
  if (type.get_type_name() != spec.type_name) {
    return make_error(ErrorCode::kInvalidArgument, "topic " + std::string(spec.name) + " carries " +
                                                       std::string(spec.type_name) + ", not " + type.get_type_name());
  }
  std::lock_guard lock(mutex_);
  const auto found = topics_.find(spec.name);
  if (found != topics_.end()) return found->second;
  if (participant_->find_type(std::string(spec.type_name)).empty()) {
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      return make_error(ErrorCode::kInternal, "cannot register DDS type " + std::string(spec.type_name));
    }
  }
  Topic* topic = participant_->create_topic(std::string(spec.name), std::string(spec.type_name), TOPIC_QOS_DEFAULT);
  if (topic == nullptr) return make_error(ErrorCode::kInternal, "cannot create topic " + std::string(spec.name));
  topics_.emplace(std::string(spec.name), topic);
  return topic;
}

}  // namespace nadine::dds
