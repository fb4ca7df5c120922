#include "roachlab/monitor/qos.hpp"

#include <algorithm>
#include <cstdio>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/publisher/qos/WriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/subscriber/qos/ReaderQos.hpp>

namespace roachlab::monitor {

namespace fdds = eprosima::fastdds::dds;

const char* to_string(Reliability v) {
  return v == Reliability::kReliable ? "RELIABLE" : "BEST_EFFORT";
}
const char* to_string(Durability v) {
  switch (v) {
    case Durability::kVolatile:
      return "VOLATILE";
    case Durability::kTransientLocal:
      return "TRANSIENT_LOCAL";
    case Durability::kTransient:
      return "TRANSIENT";
    case Durability::kPersistent:
      return "PERSISTENT";
  }
  return "?";
}
const char* to_string(Liveliness v) {
  switch (v) {
    case Liveliness::kAutomatic:
      return "AUTOMATIC";
    case Liveliness::kManualByParticipant:
      return "MANUAL_BY_PARTICIPANT";
    case Liveliness::kManualByTopic:
      return "MANUAL_BY_TOPIC";
  }
  return "?";
}
const char* to_string(Ownership v) {
  return v == Ownership::kExclusive ? "EXCLUSIVE" : "SHARED";
}
const char* to_string(DestinationOrder v) {
  return v == DestinationOrder::kBySource ? "BY_SOURCE_TIMESTAMP" : "BY_RECEPTION_TIMESTAMP";
}

std::string duration_text(std::int64_t ns) {
  if (ns == kInfinite)
    return "inf";
  char buf[48];
  if (ns % 1'000'000'000 == 0) {
    std::snprintf(buf, sizeof buf, "%lld s", static_cast<long long>(ns / 1'000'000'000));
  } else if (ns >= 1'000'000'000) {
    std::snprintf(buf, sizeof buf, "%g s", static_cast<double>(ns) * 1e-9);
  } else if (ns % 1'000'000 == 0) {
    std::snprintf(buf, sizeof buf, "%lld ms", static_cast<long long>(ns / 1'000'000));
  } else {
    std::snprintf(buf, sizeof buf, "%g ms", static_cast<double>(ns) * 1e-6);
  }
  return buf;
}

std::vector<Incompatibility> check_compatibility(const QosSummary& w, const QosSummary& r) {
  std::vector<Incompatibility> out;
  if (w.reliability < r.reliability) {
    out.push_back({"RELIABILITY", std::string("writer ") + to_string(w.reliability) + " < reader " +
                                      to_string(r.reliability)});
  }
  if (w.durability < r.durability) {
    out.push_back({"DURABILITY", std::string("writer ") + to_string(w.durability) + " < reader " +
                                     to_string(r.durability)});
  }
  if (w.deadline_ns > r.deadline_ns) {
    out.push_back({"DEADLINE", "writer period " + duration_text(w.deadline_ns) +
                                   " > reader period " + duration_text(r.deadline_ns)});
  }
  if (w.liveliness < r.liveliness) {
    out.push_back({"LIVELINESS", std::string("writer ") + to_string(w.liveliness) + " < reader " +
                                     to_string(r.liveliness)});
  }
  if (w.lease_ns > r.lease_ns) {
    out.push_back({"LIVELINESS", "writer lease " + duration_text(w.lease_ns) + " > reader lease " +
                                     duration_text(r.lease_ns)});
  }
  if (w.ownership != r.ownership) {
    out.push_back({"OWNERSHIP", std::string("writer ") + to_string(w.ownership) + " != reader " +
                                    to_string(r.ownership)});
  }
  if (w.destination_order < r.destination_order) {
    out.push_back({"DESTINATION_ORDER", std::string("writer ") + to_string(w.destination_order) +
                                            " < reader " + to_string(r.destination_order)});
  }
  // Partitions: an empty list is the default ("") partition. Names match exactly (wildcards are
  // not evaluated; roachlab uses no partitions).
  auto names = [](const std::vector<std::string>& p) {
    return p.empty() ? std::vector<std::string>{""} : p;
  };
  const auto wp = names(w.partitions), rp = names(r.partitions);
  const bool common = std::any_of(wp.begin(), wp.end(), [&](const std::string& n) {
    return std::find(rp.begin(), rp.end(), n) != rp.end();
  });
  if (!common)
    out.push_back({"PARTITION", "no partition in common"});
  return out;
}

std::string describe(const QosSummary& q) {
  std::string s = std::string(to_string(q.reliability)) + ", " + to_string(q.durability);
  if (q.deadline_ns != kInfinite)
    s += ", deadline " + duration_text(q.deadline_ns);
  if (q.lifespan_ns != kInfinite)
    s += ", lifespan " + duration_text(q.lifespan_ns);
  if (q.liveliness != Liveliness::kAutomatic || q.lease_ns != kInfinite) {
    s += std::string(", liveliness ") + to_string(q.liveliness) + " " + duration_text(q.lease_ns);
  }
  if (q.ownership == Ownership::kExclusive)
    s += ", EXCLUSIVE strength " + std::to_string(q.ownership_strength);
  if (q.destination_order == DestinationOrder::kBySource)
    s += ", BY_SOURCE_TIMESTAMP";
  for (const auto& p : q.partitions)
    s += ", partition '" + p + "'";
  return s;
}

namespace {

std::int64_t ns_of(const eprosima::fastrtps::Duration_t& d) {
  if (d.seconds == eprosima::fastrtps::Duration_t::INFINITE_SECONDS)
    return kInfinite;
  if (d.seconds < 0)
    return 0;
  return static_cast<std::int64_t>(d.seconds) * 1'000'000'000LL + d.nanosec;
}

template <class Q>
void fill_common(QosSummary& s, const Q& reliability, const fdds::DurabilityQosPolicy& durability,
                 const fdds::DeadlineQosPolicy& deadline, const fdds::LivelinessQosPolicy& live,
                 const fdds::OwnershipQosPolicy& ownership,
                 const fdds::DestinationOrderQosPolicy& order,
                 const fdds::LifespanQosPolicy& life) {
  s.reliability = reliability.kind == fdds::RELIABLE_RELIABILITY_QOS ? Reliability::kReliable
                                                                     : Reliability::kBestEffort;
  switch (durability.kind) {
    case fdds::VOLATILE_DURABILITY_QOS:
      s.durability = Durability::kVolatile;
      break;
    case fdds::TRANSIENT_LOCAL_DURABILITY_QOS:
      s.durability = Durability::kTransientLocal;
      break;
    case fdds::TRANSIENT_DURABILITY_QOS:
      s.durability = Durability::kTransient;
      break;
    case fdds::PERSISTENT_DURABILITY_QOS:
      s.durability = Durability::kPersistent;
      break;
  }
  s.deadline_ns = ns_of(deadline.period);
  switch (live.kind) {
    case fdds::AUTOMATIC_LIVELINESS_QOS:
      s.liveliness = Liveliness::kAutomatic;
      break;
    case fdds::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS:
      s.liveliness = Liveliness::kManualByParticipant;
      break;
    case fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS:
      s.liveliness = Liveliness::kManualByTopic;
      break;
  }
  s.lease_ns = ns_of(live.lease_duration);
  s.ownership =
      ownership.kind == fdds::EXCLUSIVE_OWNERSHIP_QOS ? Ownership::kExclusive : Ownership::kShared;
  s.destination_order = order.kind == fdds::BY_SOURCE_TIMESTAMP_DESTINATIONORDER_QOS
                            ? DestinationOrder::kBySource
                            : DestinationOrder::kByReception;
  s.lifespan_ns = ns_of(life.duration);
}

}  // namespace

QosSummary summarize(const fdds::WriterQos& q) {
  QosSummary s;
  fill_common(s, q.m_reliability, q.m_durability, q.m_deadline, q.m_liveliness, q.m_ownership,
              q.m_destinationOrder, q.m_lifespan);
  s.ownership_strength = static_cast<std::int32_t>(q.m_ownershipStrength.value);
  s.partitions = q.m_partition.names();
  return s;
}

QosSummary summarize(const fdds::ReaderQos& q) {
  QosSummary s;
  fill_common(s, q.m_reliability, q.m_durability, q.m_deadline, q.m_liveliness, q.m_ownership,
              q.m_destinationOrder, q.m_lifespan);
  s.partitions = q.m_partition.names();
  return s;
}

QosSummary summarize(const fdds::DataWriterQos& q) {
  QosSummary s;
  fill_common(s, q.reliability(), q.durability(), q.deadline(), q.liveliness(), q.ownership(),
              q.destination_order(), q.lifespan());
  s.ownership_strength = static_cast<std::int32_t>(q.ownership_strength().value);
  return s;
}

QosSummary summarize(const fdds::DataReaderQos& q) {
  QosSummary s;
  fill_common(s, q.reliability(), q.durability(), q.deadline(), q.liveliness(), q.ownership(),
              q.destination_order(), q.lifespan());
  return s;
}

}  // namespace roachlab::monitor
