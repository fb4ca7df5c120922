// The request/offered (RxO) QoS of one endpoint as the monitor sees it in discovery, and the DDS
// rules that decide whether a writer and a reader on the same topic can match. Pure: no DDS
// entities are created; the converters read Fast DDS's QoS structs.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace eprosima::fastdds::dds {
class WriterQos;
class ReaderQos;
class DataWriterQos;
class DataReaderQos;
}  // namespace eprosima::fastdds::dds

namespace roachlab::monitor {

// Ordered as the RxO rules compare them: a writer must offer at least what a reader requests.
enum class Reliability { kBestEffort = 0, kReliable = 1 };
enum class Durability { kVolatile = 0, kTransientLocal = 1, kTransient = 2, kPersistent = 3 };
enum class Liveliness { kAutomatic = 0, kManualByParticipant = 1, kManualByTopic = 2 };
enum class Ownership { kShared = 0, kExclusive = 1 };
enum class DestinationOrder { kByReception = 0, kBySource = 1 };

inline constexpr std::int64_t kInfinite = std::numeric_limits<std::int64_t>::max();

struct QosSummary {
  Reliability reliability = Reliability::kBestEffort;
  Durability durability = Durability::kVolatile;
  std::int64_t deadline_ns = kInfinite;  // period; kInfinite: no deadline
  Liveliness liveliness = Liveliness::kAutomatic;
  std::int64_t lease_ns = kInfinite;  // liveliness lease duration
  Ownership ownership = Ownership::kShared;
  std::int32_t ownership_strength = 0;  // writer only
  DestinationOrder destination_order = DestinationOrder::kByReception;
  std::int64_t lifespan_ns = kInfinite;
  std::vector<std::string> partitions;  // empty: the default partition
};

// One reason a writer/reader pair does not match, e.g. {"RELIABILITY", "writer BEST_EFFORT <
// reader RELIABLE"}.
struct Incompatibility {
  std::string policy;
  std::string detail;
};

// Every RxO rule of the DDS specification the pair violates (empty: compatible): reliability,
// durability and destination order kinds (offered >= requested), deadline (offered period <=
// requested), liveliness (kind offered >= requested and lease offered <= requested), ownership
// kind (equal), and partitions (at least one in common; empty means the default partition).
std::vector<Incompatibility> check_compatibility(const QosSummary& writer,
                                                 const QosSummary& reader);

// "RELIABLE, TRANSIENT_LOCAL, deadline 120 ms, liveliness MANUAL_BY_TOPIC 300 ms" (defaults and
// infinite durations left out, like dds::describe).
std::string describe(const QosSummary& qos);

const char* to_string(Reliability v);
const char* to_string(Durability v);
const char* to_string(Liveliness v);
const char* to_string(Ownership v);
const char* to_string(DestinationOrder v);
// "120 ms", "2.5 s", "inf".
std::string duration_text(std::int64_t ns);

// From the QoS Fast DDS carries in discovery data (WriterProxyData::m_qos / ReaderProxyData) and
// from a local endpoint's QoS.
QosSummary summarize(const eprosima::fastdds::dds::WriterQos& qos);
QosSummary summarize(const eprosima::fastdds::dds::ReaderQos& qos);
QosSummary summarize(const eprosima::fastdds::dds::DataWriterQos& qos);
QosSummary summarize(const eprosima::fastdds::dds::DataReaderQos& qos);

}  // namespace roachlab::monitor
