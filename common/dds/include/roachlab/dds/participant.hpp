// Participant lifecycle and typed endpoints.
//
//   dds::ParticipantSettings cfg{.service = "planner", .host = "labpc", .domain_id = 7,
//                              .qos_file = "deploy/qos/roachlab_qos.xml"};
//   dds::Participant participant(cfg);                       // loads the XML, creates the
//   participant auto writer = participant.create_writer(dds::topics::kMotorCommand); auto reader =
//   participant.create_reader(dds::topics::kRigidBodyPose,
//                                           [](const roach::RigidBodyPose& p, const SampleInfo&)
//                                           {});
//
// Endpoints keep the participant alive; the participant is deleted (with everything in it) when
// the last of them and the Participant object are gone. Reader callbacks run on a DDS thread.
#pragma once

#include <chrono>
#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "roachlab/dds/events.hpp"
#include "roachlab/dds/topics.hpp"

namespace eprosima::fastdds::dds {
class Topic;
class DomainParticipantListener;
}  // namespace eprosima::fastdds::dds

namespace roachlab::dds {

namespace fdds = eprosima::fastdds::dds;

// Any failure to set up DDS (bad QoS file, unknown profile, invalid domain, ...).
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ParticipantSettings {
  std::string service = "roachlab";   // service name; the participant is named service@host
  std::string host = "localhost";     // host name used in the participant name
  int domain_id = 0;                  // DDS domain, 0..232
  std::string qos_file;               // path of the QoS XML file (required)
  std::string transport = "default";  // participant profile "participant.<transport>"
  // Optional listener for discovery callbacks (the monitor's graph), attached at creation so no
  // announcement is missed; it must outlive the Participant and every endpoint of it. Entity
  // statuses keep going to the endpoints' own listeners.
  fdds::DomainParticipantListener* listener = nullptr;
  // Tools that must see every participant (the monitor): when Fast DDS's discovery-server list
  // ROS_DISCOVERY_SERVER is set, join those servers as a SUPER_CLIENT (which receives all
  // discovery data) instead of the CLIENT Fast DDS makes of every other participant.
  bool super_client = false;
  // DDS Security: a bundle folder made by deploy/security (dds/security.hpp lists its files).
  // Empty: no security (a participant that then cannot join a secured lab's domain).
  std::string security_dir;
};

// Properties every roachlab participant announces (propagated in discovery), so that a monitor
// can tell which service, host and process a participant is.
inline constexpr const char* kPropertyService = "roachlab.service";
inline constexpr const char* kPropertyHost = "roachlab.host";
inline constexpr const char* kPropertyPid = "roachlab.pid";

// Metadata handed to reader callbacks with each sample.
struct SampleMeta {
  std::int64_t source_timestamp_ns = 0;     // writer's clock when written
  std::int64_t reception_timestamp_ns = 0;  // our clock when received
  std::string writer_guid;                  // publication GUID, text
};

namespace detail {
class ParticipantCore;
class WriterListener;
class ReaderListener;

// Type-erased endpoint plumbing shared by every Writer<T> / Reader<T>.
class WriterBase {
 public:
  WriterBase(std::shared_ptr<ParticipantCore> core, fdds::TypeSupport type, std::string_view topic,
             std::string_view role, std::optional<std::uint32_t> ownership_strength = {});
  ~WriterBase();
  WriterBase(const WriterBase&) = delete;
  WriterBase& operator=(const WriterBase&) = delete;

  bool write_raw(void* sample);
  bool assert_liveliness();
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout);
  const EndpointCounters& counters() const;
  const std::string& topic_name() const { return topic_; }
  const fdds::DataWriterQos& qos() const;
  std::int32_t matched() const;

 private:
  std::shared_ptr<ParticipantCore> core_;
  std::string topic_;
  std::unique_ptr<WriterListener> listener_;
  fdds::DataWriter* writer_ = nullptr;
};

class ReaderBase {
 public:
  using RawCallback = std::function<void(fdds::DataReader&)>;
  ReaderBase(std::shared_ptr<ParticipantCore> core, fdds::TypeSupport type, std::string_view topic,
             std::string_view role, RawCallback on_data);
  ~ReaderBase();
  ReaderBase(const ReaderBase&) = delete;
  ReaderBase& operator=(const ReaderBase&) = delete;

  const EndpointCounters& counters() const;
  const std::string& topic_name() const { return topic_; }
  const fdds::DataReaderQos& qos() const;
  std::int32_t matched() const;
  void count_sample();

 private:
  std::shared_ptr<ParticipantCore> core_;
  std::string topic_;
  std::unique_ptr<ReaderListener> listener_;
  fdds::DataReader* reader_ = nullptr;
};

SampleMeta make_meta(const fdds::SampleInfo& info);
}  // namespace detail

template <class T>
class Writer {
 public:
  Writer(std::shared_ptr<detail::ParticipantCore> core, const Topic<T>& topic,
         std::string_view role, std::optional<std::uint32_t> ownership_strength = {})
      : base_(std::move(core), fdds::TypeSupport(new typename PubSubTypeOf<T>::type()), topic.name,
              role, ownership_strength) {}

  // Publishes one sample; false (and counted in write_failures) if DDS refused it.
  bool write(const T& sample) { return base_.write_raw(const_cast<T*>(&sample)); }
  bool assert_liveliness() { return base_.assert_liveliness(); }
  // Reliable writers: waits until every matched reader acknowledged what was written (true), or
  // the timeout passed (false). Use it before exiting so the last sample is not lost.
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) {
    return base_.wait_for_acknowledgments(timeout);
  }
  std::int32_t matched() const { return base_.matched(); }
  const EndpointCounters& counters() const { return base_.counters(); }
  const std::string& topic_name() const { return base_.topic_name(); }
  const fdds::DataWriterQos& qos() const { return base_.qos(); }

 private:
  detail::WriterBase base_;
};

template <class T>
class Reader {
 public:
  using Callback = std::function<void(const T&, const SampleMeta&)>;

  Reader(std::shared_ptr<detail::ParticipantCore> core, const Topic<T>& topic,
         std::string_view role, Callback callback)
      : callback_(std::move(callback)),
        base_(std::move(core), fdds::TypeSupport(new typename PubSubTypeOf<T>::type()), topic.name,
              role, [this](fdds::DataReader& reader) { drain(reader); }) {}

  std::int32_t matched() const { return base_.matched(); }
  const EndpointCounters& counters() const { return base_.counters(); }
  const std::string& topic_name() const { return base_.topic_name(); }
  const fdds::DataReaderQos& qos() const { return base_.qos(); }

 private:
  void drain(fdds::DataReader& reader) {
    fdds::SampleInfo info;
    while (reader.take_next_sample(&scratch_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data)
        continue;
      base_.count_sample();
      if (callback_)
        callback_(scratch_, detail::make_meta(info));
    }
  }

  Callback callback_;
  T scratch_{};  // reused for every sample; touched only by the DDS listener thread
  detail::ReaderBase base_;
};

class Participant {
 public:
  // Loads cfg.qos_file, creates the participant from profile participant.<transport> and names
  // it service@host. Throws DdsError with the reason on any failure.
  explicit Participant(const ParticipantSettings& cfg);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  const std::string& name() const;
  int domain_id() const;

  // Endpoints use the topic's QoS role unless another role is given. Unknown role: DdsError.
  // `ownership_strength` (EXCLUSIVE-ownership topics such as MotorCommand): this writer's
  // strength instead of the profile's, set before the writer is created so that readers never see
  // it with another (Fast DDS 2.9 does not re-arbitrate ownership when the strength changes).
  template <class T>
  std::unique_ptr<Writer<T>> create_writer(const Topic<T>& topic, std::string_view role = {},
                                           std::optional<std::uint32_t> ownership_strength = {}) {
    return std::make_unique<Writer<T>>(core_, topic, role.empty() ? topic.role : role,
                                       ownership_strength);
  }
  template <class T>
  std::unique_ptr<Reader<T>> create_reader(const Topic<T>& topic,
                                           typename Reader<T>::Callback callback,
                                           std::string_view role = {}) {
    return std::make_unique<Reader<T>>(core_, topic, role.empty() ? topic.role : role,
                                       std::move(callback));
  }

  // Called (on DDS threads) for every status event of every endpoint of this participant, after
  // it has been counted. Set it before creating endpoints.
  void set_event_callback(EventCallback callback);

  // QoS a role resolves to, as loaded from the XML file (DdsError if the role is unknown).
  fdds::DataWriterQos writer_qos(std::string_view role) const;
  fdds::DataReaderQos reader_qos(std::string_view role) const;

 private:
  std::shared_ptr<detail::ParticipantCore> core_;
};

// Loads a QoS XML file into the process's profile registry (idempotent per path). Throws DdsError
// if the file is missing or malformed.
void load_qos_file(const std::string& path);

}  // namespace roachlab::dds
