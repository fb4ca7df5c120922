#include "roachlab/dds/participant.hpp"

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <unistd.h>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "roachlab/core/log.hpp"
#include "roachlab/dds/security.hpp"

namespace roachlab::dds {

using eprosima::fastrtps::types::ReturnCode_t;

const char* event_name(EventKind kind) {
  switch (kind) {
    case EventKind::kMatched:
      return "matched";
    case EventKind::kUnmatched:
      return "unmatched";
    case EventKind::kDeadlineMissed:
      return "deadline_missed";
    case EventKind::kLivelinessLost:
      return "liveliness_lost";
    case EventKind::kLivelinessRecovered:
      return "liveliness_recovered";
    case EventKind::kIncompatibleQos:
      return "incompatible_qos";
    case EventKind::kSampleLost:
      return "sample_lost";
    case EventKind::kSampleRejected:
      return "sample_rejected";
  }
  return "?";
}

namespace {

std::mutex g_qos_mutex;
std::set<std::string> g_loaded_qos_files;  // guarded by g_qos_mutex

std::string policy_name(fdds::QosPolicyId_t id) {
  switch (id) {
    case fdds::DURABILITY_QOS_POLICY_ID:
      return "DURABILITY";
    case fdds::DEADLINE_QOS_POLICY_ID:
      return "DEADLINE";
    case fdds::LIVELINESS_QOS_POLICY_ID:
      return "LIVELINESS";
    case fdds::RELIABILITY_QOS_POLICY_ID:
      return "RELIABILITY";
    case fdds::OWNERSHIP_QOS_POLICY_ID:
      return "OWNERSHIP";
    case fdds::DESTINATIONORDER_QOS_POLICY_ID:
      return "DESTINATION_ORDER";
    case fdds::PRESENTATION_QOS_POLICY_ID:
      return "PRESENTATION";
    case fdds::PARTITION_QOS_POLICY_ID:
      return "PARTITION";
    case fdds::DATAREPRESENTATION_QOS_POLICY_ID:
      return "DATA_REPRESENTATION";
    default:
      return "policy#" + std::to_string(static_cast<int>(id));
  }
}

std::int64_t to_ns(const eprosima::fastrtps::rtps::Time_t& t) {
  return static_cast<std::int64_t>(t.seconds()) * 1'000'000'000LL + t.nanosec();
}

}  // namespace

void load_qos_file(const std::string& path) {
  std::lock_guard<std::mutex> lock(g_qos_mutex);
  if (g_loaded_qos_files.count(path) != 0)
    return;
  if (path.empty()) {
    throw DdsError("no QoS file given (flag --qos-file or ROACHLAB_QOS_FILE)");
  }
  if (!std::filesystem::is_regular_file(path)) {
    throw DdsError("QoS file not found: " + path);
  }
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // Load the environment/default profiles first so that reading default QoS afterwards does not
  // replace ours (Fast DDS loads them lazily on first use otherwise).
  factory->load_profiles();
  if (factory->load_XML_profiles_file(path) != ReturnCode_t::RETCODE_OK) {
    throw DdsError("QoS file could not be parsed: " + path +
                   " (Fast DDS prints the XML error above)");
  }
  g_loaded_qos_files.insert(path);
}

namespace detail {

class ParticipantCore {
 public:
  explicit ParticipantCore(const ParticipantSettings& cfg) {
    if (cfg.domain_id < 0 || cfg.domain_id > 232) {
      throw DdsError("DDS domain id must be 0..232, got " + std::to_string(cfg.domain_id));
    }
    load_qos_file(cfg.qos_file);
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    const std::string profile = "participant." + cfg.transport;
    fdds::DomainParticipantQos pqos;
    if (factory->get_participant_qos_from_profile(profile, pqos) != ReturnCode_t::RETCODE_OK) {
      throw DdsError("unknown transport '" + cfg.transport + "': no participant profile '" +
                     profile + "' in " + cfg.qos_file);
    }
    name_ = cfg.service + "@" + cfg.host;
    pqos.name(name_);
    auto& props = pqos.properties().properties();
    props.emplace_back(kPropertyService, cfg.service, true);
    props.emplace_back(kPropertyHost, cfg.host, true);
    props.emplace_back(kPropertyPid, std::to_string(::getpid()), true);
    if (!cfg.security_dir.empty()) {
      // The builtin plugins: PKI-DH authentication, permissions access control, AES-GCM-GMAC.
      const SecurityBundle b = security_bundle(cfg.security_dir);
      const auto set = [&](const char* key, const std::string& value) {
        props.emplace_back(key, value);
      };
      set("dds.sec.auth.plugin", "builtin.PKI-DH");
      set("dds.sec.auth.builtin.PKI-DH.identity_ca", "file://" + b.identity_ca);
      set("dds.sec.auth.builtin.PKI-DH.identity_certificate", "file://" + b.certificate);
      set("dds.sec.auth.builtin.PKI-DH.private_key", "file://" + b.private_key);
      set("dds.sec.access.plugin", "builtin.Access-Permissions");
      set("dds.sec.access.builtin.Access-Permissions.permissions_ca", "file://" + b.permissions_ca);
      set("dds.sec.access.builtin.Access-Permissions.governance", "file://" + b.governance);
      set("dds.sec.access.builtin.Access-Permissions.permissions", "file://" + b.permissions);
      set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
    }
    if (cfg.super_client) {
      auto& discovery = pqos.wire_protocol().builtin.discovery_config;
      eprosima::fastdds::rtps::RemoteServerList_t servers;
      if (discovery.discoveryProtocol == eprosima::fastrtps::rtps::DiscoveryProtocol::SIMPLE &&
          eprosima::fastdds::rtps::load_environment_server_info(servers) && !servers.empty()) {
        discovery.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol::SUPER_CLIENT;
        discovery.m_DiscoveryServers = servers;
      }
    }
    domain_id_ = cfg.domain_id;
    participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(cfg.domain_id), pqos,
                                               cfg.listener, fdds::StatusMask::none());
    if (participant_ == nullptr) {
      throw DdsError("could not create DDS participant " + name_ + " on domain " +
                     std::to_string(cfg.domain_id) + " with profile " + profile +
                     (cfg.security_dir.empty()
                          ? std::string()
                          : " and security bundle " + cfg.security_dir +
                                " (Fast DDS logs why: a certificate or key that does not load, "
                                "a document not signed by the permissions CA, or permissions "
                                "that do not grant this domain)"));
    }
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (publisher_ == nullptr || subscriber_ == nullptr) {
      destroy();
      throw DdsError("could not create publisher/subscriber for " + name_);
    }
  }

  ~ParticipantCore() { destroy(); }

  fdds::Topic* topic(fdds::TypeSupport& type, const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = topics_.find(name);
    if (it != topics_.end()) {
      if (it->second->get_type_name() != type.get_type_name()) {
        throw DdsError("topic " + name + " already used with type " + it->second->get_type_name());
      }
      return it->second;
    }
    if (participant_->find_type(type.get_type_name()).get() == nullptr) {
      if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
        throw DdsError("could not register type " + type.get_type_name());
      }
    }
    fdds::Topic* t =
        participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (t == nullptr)
      throw DdsError("could not create topic " + name +
                     " (with DDS Security, this identity's permissions may not grant it)");
    topics_.emplace(name, t);
    return t;
  }

  fdds::DataWriterQos writer_qos(std::string_view role) const {
    fdds::DataWriterQos qos;
    const std::string profile = std::string(role) + ".writer";
    if (publisher_->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
      throw DdsError("unknown QoS role '" + std::string(role) + "': no profile '" + profile + "'");
    }
    return qos;
  }

  fdds::DataReaderQos reader_qos(std::string_view role) const {
    fdds::DataReaderQos qos;
    const std::string profile = std::string(role) + ".reader";
    if (subscriber_->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
      throw DdsError("unknown QoS role '" + std::string(role) + "': no profile '" + profile + "'");
    }
    return qos;
  }

  void emit(const Event& event) {
    EventCallback cb;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      cb = callback_;
    }
    if (cb)
      cb(event);
  }

  void set_callback(EventCallback cb) {
    std::lock_guard<std::mutex> lock(mutex_);
    callback_ = std::move(cb);
  }

  fdds::Publisher* publisher() { return publisher_; }
  fdds::Subscriber* subscriber() { return subscriber_; }
  const std::string& name() const { return name_; }
  int domain_id() const { return domain_id_; }

 private:
  void destroy() {
    if (participant_ == nullptr)
      return;
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    participant_ = nullptr;
  }

  std::mutex mutex_;
  std::string name_;
  int domain_id_ = 0;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, fdds::Topic*> topics_;
  EventCallback callback_;
};

// ------------------------------------------------------------------------------ listeners

class WriterListener : public fdds::DataWriterListener {
 public:
  WriterListener(ParticipantCore& core, std::string topic)
      : core_(core), topic_(std::move(topic)) {}

  void on_publication_matched(fdds::DataWriter*,
                              const fdds::PublicationMatchedStatus& status) override {
    counters.current_matches = status.current_count;
    const bool up = status.current_count_change > 0;
    (up ? counters.matched : counters.unmatched) += 1;
    core_.emit({up ? EventKind::kMatched : EventKind::kUnmatched, true, topic_,
                "readers=" + std::to_string(status.current_count),
                static_cast<std::int64_t>(status.total_count)});
  }
  void on_offered_deadline_missed(fdds::DataWriter*,
                                  const fdds::OfferedDeadlineMissedStatus& status) override {
    counters.deadline_missed += 1;
    core_.emit({EventKind::kDeadlineMissed, true, topic_, "offered deadline missed",
                static_cast<std::int64_t>(status.total_count)});
  }
  void on_offered_incompatible_qos(fdds::DataWriter*,
                                   const fdds::OfferedIncompatibleQosStatus& status) override {
    counters.incompatible_qos += 1;
    core_.emit({EventKind::kIncompatibleQos, true, topic_,
                "reader requests incompatible " + policy_name(status.last_policy_id),
                static_cast<std::int64_t>(status.total_count)});
  }
  void on_liveliness_lost(fdds::DataWriter*, const fdds::LivelinessLostStatus& status) override {
    counters.liveliness_lost += 1;
    core_.emit({EventKind::kLivelinessLost, true, topic_, "this writer lost liveliness",
                static_cast<std::int64_t>(status.total_count)});
  }

  EndpointCounters counters;

 private:
  ParticipantCore& core_;
  std::string topic_;
};

class ReaderListener : public fdds::DataReaderListener {
 public:
  ReaderListener(ParticipantCore& core, std::string topic, ReaderBase::RawCallback on_data)
      : core_(core), topic_(std::move(topic)), on_data_(std::move(on_data)) {}

  void on_data_available(fdds::DataReader* reader) override {
    if (on_data_)
      on_data_(*reader);
  }
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& status) override {
    counters.current_matches = status.current_count;
    const bool up = status.current_count_change > 0;
    (up ? counters.matched : counters.unmatched) += 1;
    core_.emit({up ? EventKind::kMatched : EventKind::kUnmatched, false, topic_,
                "writers=" + std::to_string(status.current_count),
                static_cast<std::int64_t>(status.total_count)});
  }
  void on_requested_deadline_missed(fdds::DataReader*,
                                    const fdds::RequestedDeadlineMissedStatus& status) override {
    // DDS keeps reporting an instance whose writer has left (or lost liveliness) every deadline
    // period forever; such a writer is reported by the matched / liveliness counters, and an idle
    // reader's deadline count stays flat.
    // Topics with an infinite AUTOMATIC lease never report liveliness: there a matched writer is
    // taken as alive.
    const bool liveliness_tracked =
        counters.liveliness_lost.load() > 0 || counters.liveliness_recovered.load() > 0;
    if (counters.current_matches.load() <= 0 ||
        (liveliness_tracked && counters.alive_writers.load() <= 0))
      return;
    counters.deadline_missed += 1;
    core_.emit({EventKind::kDeadlineMissed, false, topic_, "requested deadline missed",
                static_cast<std::int64_t>(status.total_count)});
  }
  void on_liveliness_changed(fdds::DataReader*,
                             const fdds::LivelinessChangedStatus& status) override {
    counters.alive_writers = status.alive_count;
    if (status.not_alive_count_change > 0) {
      counters.liveliness_lost += 1;
      core_.emit({EventKind::kLivelinessLost, false, topic_,
                  "alive writers=" + std::to_string(status.alive_count),
                  static_cast<std::int64_t>(status.not_alive_count)});
    }
    if (status.alive_count_change > 0) {
      counters.liveliness_recovered += 1;
      core_.emit({EventKind::kLivelinessRecovered, false, topic_,
                  "alive writers=" + std::to_string(status.alive_count),
                  static_cast<std::int64_t>(status.alive_count)});
    }
  }
  void on_requested_incompatible_qos(fdds::DataReader*,
                                     const fdds::RequestedIncompatibleQosStatus& status) override {
    counters.incompatible_qos += 1;
    core_.emit({EventKind::kIncompatibleQos, false, topic_,
                "writer offers incompatible " + policy_name(status.last_policy_id),
                static_cast<std::int64_t>(status.total_count)});
  }
  void on_sample_lost(fdds::DataReader*, const fdds::SampleLostStatus& status) override {
    counters.samples_lost += static_cast<std::uint64_t>(status.total_count_change);
    core_.emit(
        {EventKind::kSampleLost, false, topic_, "", static_cast<std::int64_t>(status.total_count)});
  }
  void on_sample_rejected(fdds::DataReader*, const fdds::SampleRejectedStatus& status) override {
    counters.samples_rejected += static_cast<std::uint64_t>(status.total_count_change);
    core_.emit({EventKind::kSampleRejected, false, topic_, "",
                static_cast<std::int64_t>(status.total_count)});
  }

  EndpointCounters counters;

 private:
  ParticipantCore& core_;
  std::string topic_;
  ReaderBase::RawCallback on_data_;
};

// ------------------------------------------------------------------------------ endpoints

WriterBase::WriterBase(std::shared_ptr<ParticipantCore> core, fdds::TypeSupport type,
                       std::string_view topic, std::string_view role,
                       std::optional<std::uint32_t> ownership_strength)
    : core_(std::move(core)), topic_(topic) {
  fdds::DataWriterQos qos = core_->writer_qos(role);
  if (ownership_strength)
    qos.ownership_strength().value = *ownership_strength;
  fdds::Topic* t = core_->topic(type, topic_);
  listener_ = std::make_unique<WriterListener>(*core_, topic_);
  writer_ = core_->publisher()->create_datawriter(t, qos, listener_.get(), fdds::StatusMask::all());
  if (writer_ == nullptr) {
    throw DdsError("could not create writer on " + topic_ + " with QoS role " + std::string(role) +
                   " (with DDS Security, this identity's permissions may not allow publishing it)");
  }
}

WriterBase::~WriterBase() {
  if (writer_ != nullptr) {
    writer_->set_listener(nullptr);
    core_->publisher()->delete_datawriter(writer_);
  }
}

bool WriterBase::write_raw(void* sample) {
  if (!writer_->write(sample)) {
    listener_->counters.write_failures += 1;
    return false;
  }
  listener_->counters.samples += 1;
  return true;
}

bool WriterBase::assert_liveliness() {
  return writer_->assert_liveliness() == ReturnCode_t::RETCODE_OK;
}
const EndpointCounters& WriterBase::counters() const {
  return listener_->counters;
}
const fdds::DataWriterQos& WriterBase::qos() const {
  return writer_->get_qos();
}
bool WriterBase::wait_for_acknowledgments(std::chrono::milliseconds timeout) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count();
  const eprosima::fastrtps::Duration_t d(static_cast<std::int32_t>(ns / 1'000'000'000),
                                         static_cast<std::uint32_t>(ns % 1'000'000'000));
  return writer_->wait_for_acknowledgments(d) ==
         eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
}

std::int32_t WriterBase::matched() const {
  return listener_->counters.current_matches.load();
}

ReaderBase::ReaderBase(std::shared_ptr<ParticipantCore> core, fdds::TypeSupport type,
                       std::string_view topic, std::string_view role, RawCallback on_data)
    : core_(std::move(core)), topic_(topic) {
  const fdds::DataReaderQos qos = core_->reader_qos(role);
  fdds::Topic* t = core_->topic(type, topic_);
  listener_ = std::make_unique<ReaderListener>(*core_, topic_, std::move(on_data));
  reader_ =
      core_->subscriber()->create_datareader(t, qos, listener_.get(), fdds::StatusMask::all());
  if (reader_ == nullptr) {
    throw DdsError("could not create reader on " + topic_ + " with QoS role " + std::string(role) +
                   " (with DDS Security, this identity's permissions may not allow reading it)");
  }
}

ReaderBase::~ReaderBase() {
  if (reader_ != nullptr) {
    reader_->set_listener(nullptr);
    core_->subscriber()->delete_datareader(reader_);
  }
}

const EndpointCounters& ReaderBase::counters() const {
  return listener_->counters;
}
const fdds::DataReaderQos& ReaderBase::qos() const {
  return reader_->get_qos();
}
std::int32_t ReaderBase::matched() const {
  return listener_->counters.current_matches.load();
}
void ReaderBase::count_sample() {
  listener_->counters.samples += 1;
}

SampleMeta make_meta(const fdds::SampleInfo& info) {
  SampleMeta meta;
  meta.source_timestamp_ns = to_ns(info.source_timestamp);
  meta.reception_timestamp_ns = to_ns(info.reception_timestamp);
  std::ostringstream guid;
  guid << info.sample_identity.writer_guid();
  meta.writer_guid = guid.str();
  return meta;
}

}  // namespace detail

// ------------------------------------------------------------------------------ Participant

Participant::Participant(const ParticipantSettings& cfg)
    : core_(std::make_shared<detail::ParticipantCore>(cfg)) {
  log::info("DDS participant ", core_->name(), " on domain ", cfg.domain_id, " (transport ",
            cfg.transport, ", QoS ", cfg.qos_file, ")");
}

Participant::~Participant() = default;

const std::string& Participant::name() const {
  return core_->name();
}
int Participant::domain_id() const {
  return core_->domain_id();
}
void Participant::set_event_callback(EventCallback callback) {
  core_->set_callback(std::move(callback));
}
fdds::DataWriterQos Participant::writer_qos(std::string_view role) const {
  return core_->writer_qos(role);
}
fdds::DataReaderQos Participant::reader_qos(std::string_view role) const {
  return core_->reader_qos(role);
}

}  // namespace roachlab::dds
